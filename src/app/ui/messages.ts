/** The message area: every error and notice is shown here as text (never an alert box). */
import type { StatusMessage } from '../state/types';
import { $, setText } from './dom';

export class MessageArea {
  private readonly root = $('.message');
  private readonly text = $('.message-text', this.root);
  private shown: StatusMessage | null = null;

  constructor(onDismiss: () => void) {
    $('.message-close', this.root).addEventListener('click', onDismiss);
  }

  show(status: StatusMessage | null): void {
    if (status === this.shown) return;
    this.shown = status;
    this.root.hidden = status === null;
    if (status === null) return;
    this.root.dataset.kind = status.kind;
    setText(this.text, status.text);
  }
}
