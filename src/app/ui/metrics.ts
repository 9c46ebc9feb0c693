/**
 * The metrics panel: design §5 metrics for the input and the output side by side, the
 * per-segment lengths before/after with cycles removed/added, and the recompute time.
 * Rebuilt (as text nodes) whenever the result changes.
 */
import type { AnyEditResult } from '../../core/edit/types';
import { inSpeedBand } from '../../core/metrics/metrics';
import type { MotionMetrics } from '../../core/metrics/types';
import { el } from './dom';
import { fixed } from './format';

type Row = readonly [label: string, input: string, output: string, lowerIsBetter: boolean | null];

function metricRows(a: MotionMetrics, b: MotionMetrics): Row[] {
  const ratio = (m: MotionMetrics) =>
    m.speedRatio ? `${fixed(m.speedRatio.min, 2)}–${fixed(m.speedRatio.max, 2)}` : '–';
  const fidelity = (m: MotionMetrics) =>
    m.pathFidelity ? `${fixed(m.pathFidelity.meanCm)} / ${fixed(m.pathFidelity.maxCm)}` : '–';
  return [
    ['frames', String(a.frames), String(b.frames), null],
    ['travel (m)', fixed(a.travelCm / 100, 2), fixed(b.travelCm / 100, 2), null],
    ['skate mean (cm)', fixed(a.skate.meanCm, 2), fixed(b.skate.meanCm, 2), true],
    ['skate p95 (cm)', fixed(a.skate.p95Cm, 2), fixed(b.skate.p95Cm, 2), true],
    ['skate (cm/m)', fixed(a.skate.cmPerMetre, 2), fixed(b.skate.cmPerMetre, 2), true],
    ['speed ratio', ratio(a), ratio(b), null],
    ['path fit mean/max (cm)', fidelity(a), fidelity(b), null],
    ['pose max Δ (°)', fixed(a.poseMaxDeltaDeg), fixed(b.poseMaxDeltaDeg), true],
    ['IK misses (frames)', String(a.reach.frames), String(b.reach.frames), true],
    [
      'bone length error',
      fixed(a.boneLengthMaxError * 100, 3) + ' %',
      fixed(b.boneLengthMaxError * 100, 3) + ' %',
      true,
    ],
  ];
}

function table(
  head: readonly string[],
  rows: readonly (readonly string[])[],
  classes?: (r: number, c: number) => string,
): HTMLTableElement {
  const t = el('table');
  const tr = el('tr');
  for (const h of head) tr.appendChild(el('th', '', h));
  t.appendChild(tr);
  rows.forEach((row, r) => {
    const line = el('tr');
    row.forEach((cell, c) => line.appendChild(el('td', classes ? classes(r, c) : '', cell)));
    t.appendChild(line);
  });
  return t;
}

export class MetricsPanel {
  private readonly root: HTMLElement;
  private shown: AnyEditResult | null | undefined;

  constructor(root: HTMLElement) {
    this.root = root;
  }

  /** cmPerUnit converts the segment lengths (clip units) to metres. */
  show(result: AnyEditResult | null, cmPerUnit: number, recomputeMs: number): void {
    if (result === this.shown) return;
    const output = result === null ? null : result.report.metrics.output;
    // A drag preview has no output metrics: the tables keep the last full result's.
    if (result !== null && output === null) return;
    this.shown = result;
    this.root.replaceChildren();
    if (result === null || output === null) {
      this.root.appendChild(el('p', '', 'No edit yet: the clip has no editable path.'));
      return;
    }
    const { report } = result;
    const { input } = report.metrics;
    this.root.appendChild(el('h3', '', `Metrics · ${report.method}`));
    const rows = metricRows(input, output);
    this.root.appendChild(
      table(
        ['', 'input', 'output'],
        rows.map((r) => [r[0], r[1], r[2]]),
        (r, c) => {
          if (c === 2 && rows[r][0] === 'speed ratio' && output.speedRatio) {
            // The band, not a comparison with the input (whose ratios are all 1).
            const { min, max } = output.speedRatio;
            return inSpeedBand(min) && inSpeedBand(max) ? '' : 'worse';
          }
          if (c !== 2 || rows[r][3] === null) return '';
          const a = parseFloat(rows[r][1]);
          const b = parseFloat(rows[r][2]);
          if (!Number.isFinite(a) || !Number.isFinite(b) || Math.abs(a - b) < 1e-9) return '';
          return b < a === rows[r][3] ? 'better' : 'worse';
        },
      ),
    ).dataset.testid = 'metrics-table';

    this.root.appendChild(el('h3', '', 'Segments'));
    const m = cmPerUnit / 100;
    const segs = report.segments.map((s) => [
      `${s.from + 1}→${s.to + 1}`,
      fixed(s.lengthBefore * m, 2),
      fixed(s.lengthAfter * m, 2),
      s.cyclesDeleted > 0
        ? `−${s.cyclesDeleted}`
        : s.cyclesInserted > 0
          ? `+${s.cyclesInserted}`
          : '0',
      fixed(s.speedRatio, 2),
    ]);
    this.root.appendChild(
      table(['seg', 'before m', 'after m', 'cycles', 'speed'], segs),
    ).dataset.testid = 'segments-table';
    const deleted = report.segments.reduce((n, s) => n + s.cyclesDeleted, 0);
    const inserted = report.segments.reduce((n, s) => n + s.cyclesInserted, 0);
    const summary = el(
      'p',
      '',
      `${report.framesIn} → ${report.framesOut} frames · cycles removed ${deleted}, added ${inserted} · edit ${fixed(report.ms, 1)} ms (recompute ${fixed(recomputeMs, 1)} ms)`,
    );
    summary.dataset.testid = 'edit-summary';
    this.root.appendChild(summary);
    for (const w of report.warnings.slice(0, 5)) this.root.appendChild(el('p', 'worse', w));
  }
}
