/** The help overlay: shortcuts and the colour legend, built from the same tables the code uses. */
import { LEGEND, cssColor } from '../scene/colors';
import { SHORTCUT_HELP } from '../interaction/shortcuts';
import { $, el } from './dom';

export class HelpOverlay {
  private readonly root = $('.help');

  constructor(onClose: () => void) {
    const shortcuts = $('.shortcuts', this.root);
    for (const [keys, what] of SHORTCUT_HELP) {
      const tr = el('tr');
      const k = el('td');
      k.appendChild(el('kbd', '', keys));
      tr.append(k, el('td', '', what));
      shortcuts.appendChild(tr);
    }
    const legend = $('.legend', this.root);
    for (const [name, what] of LEGEND) {
      const li = el('li');
      const swatch = el('span', 'swatch');
      swatch.style.background = cssColor(name);
      li.append(swatch, el('span', '', what));
      legend.appendChild(li);
    }
    this.root.addEventListener('click', (e) => {
      if (e.target === this.root) onClose();
    });
    $('[data-action="help-close"]', this.root).addEventListener('click', onClose);
  }

  show(visible: boolean): void {
    this.root.hidden = !visible;
  }
}
