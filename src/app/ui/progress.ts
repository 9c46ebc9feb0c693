/** The progress bar shown while a clip parses. */
import { $, setText } from './dom';

export class ProgressBar {
  private readonly root = $('.progress');
  private readonly fill = $('.progress-fill', this.root);
  private readonly label = $('.progress-label', this.root);

  show(loading: { readonly name: string; readonly fraction: number } | null): void {
    this.root.hidden = loading === null;
    if (loading === null) return;
    const pct = Math.round(Math.max(0, Math.min(1, loading.fraction)) * 100);
    this.fill.style.width = `${pct}%`;
    this.root.dataset.fraction = String(loading.fraction);
    setText(this.label, `Opening ${loading.name} … ${pct} %`);
  }
}
