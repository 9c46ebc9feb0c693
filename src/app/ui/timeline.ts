/**
 * The timeline strip: two rows on a 2D canvas.
 *   top    — the SOURCE clip: its motion cycles (general / special), deleted runs in red,
 *            a tick at the source frame being shown;
 *   bottom — the OUTPUT clip: each column coloured by the cycle of its source frame
 *            (report.frameMap), inserted runs in violet, seams of deletions as red ticks,
 *            an underline under each cycle whose speed ratio leaves the ±10 % band, and the
 *            playhead.
 * The static part is drawn once per result into an offscreen canvas; a playhead move only
 * blits it and draws two lines. Pointer down / drag scrubs.
 */
import type { Analysis } from '../../core/analysis/types';
import type { Cycle } from '../../core/gait/types';
import type { AnyEditResult } from '../../core/edit/types';
import { inSpeedBand } from '../../core/metrics/metrics';
import { cssColor } from '../scene/colors';

function cycleIndex(cycles: readonly Cycle[], frame: number): number {
  let lo = 0;
  let hi = cycles.length - 1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    const c = cycles[mid];
    if (frame < c.start) hi = mid - 1;
    else if (frame >= c.end) lo = mid + 1;
    else return mid;
  }
  return -1;
}

export class Timeline {
  private readonly canvas: HTMLCanvasElement;
  private readonly cache = document.createElement('canvas');
  private analysis: Analysis | null = null;
  private result: AnyEditResult | null = null;
  private framesOut = 0;
  private framesIn = 0;
  private dirty = true;
  private scrubbing = -1;

  constructor(canvas: HTMLCanvasElement, onScrub: (frame: number) => void) {
    this.canvas = canvas;
    const toFrame = (clientX: number): number => {
      const rect = canvas.getBoundingClientRect();
      const t = Math.max(0, Math.min(1, (clientX - rect.left) / Math.max(1, rect.width)));
      return Math.round(t * Math.max(0, this.framesOut - 1));
    };
    canvas.addEventListener('pointerdown', (e) => {
      if (this.framesOut === 0) return;
      this.scrubbing = e.pointerId;
      canvas.setPointerCapture(e.pointerId);
      onScrub(toFrame(e.clientX));
    });
    canvas.addEventListener('pointermove', (e) => {
      if (e.pointerId === this.scrubbing) onScrub(toFrame(e.clientX));
    });
    const stop = (e: PointerEvent) => {
      if (e.pointerId === this.scrubbing) this.scrubbing = -1;
    };
    canvas.addEventListener('pointerup', stop);
    canvas.addEventListener('pointercancel', stop);
    this.cssWidth = canvas.clientWidth;
    this.cssHeight = canvas.clientHeight;
    new ResizeObserver((entries) => {
      const box = entries[entries.length - 1].contentRect;
      this.cssWidth = box.width;
      this.cssHeight = box.height;
      this.dirty = true;
      this.draw(this.lastPlayhead, this.lastSource);
    }).observe(canvas);
  }

  setData(analysis: Analysis | null, result: AnyEditResult | null, framesIn: number): void {
    if (analysis === this.analysis && result === this.result && framesIn === this.framesIn) return;
    this.analysis = analysis;
    this.result = result;
    this.framesIn = framesIn;
    this.framesOut = result ? result.report.framesOut : framesIn;
    this.dirty = true;
  }

  private lastPlayhead = 0;
  private lastSource = 0;
  /**
   * The canvas's CSS size, kept by the ResizeObserver: draw runs in every frame's sync, after
   * DOM writes, where reading clientWidth would force a style and layout pass (~7–10 ms per
   * frame measured on the software compositor while dragging).
   */
  private cssWidth = 0;
  private cssHeight = 0;

  draw(playhead: number, sourceFrame: number): void {
    if (
      !this.dirty &&
      playhead === this.lastPlayhead &&
      sourceFrame === this.lastSource &&
      this.sized()
    )
      return;
    this.lastPlayhead = playhead;
    this.lastSource = sourceFrame;
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const width = Math.max(1, Math.round(this.cssWidth * dpr));
    const height = Math.max(1, Math.round(this.cssHeight * dpr));
    if (this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
      this.dirty = true;
    }
    if (this.dirty) this.drawStatic(width, height);
    const ctx = this.canvas.getContext('2d');
    if (!ctx) return;
    ctx.clearRect(0, 0, width, height);
    ctx.drawImage(this.cache, 0, 0);
    const half = height / 2;
    ctx.fillStyle = cssColor('playhead');
    if (this.framesIn > 1) {
      const xs = (sourceFrame / (this.framesIn - 1)) * (width - 1);
      ctx.fillRect(Math.round(xs) - 1, 0, 2 * dpr, half - dpr);
    }
    if (this.framesOut > 1) {
      const xo = (playhead / (this.framesOut - 1)) * (width - 1);
      ctx.fillRect(Math.round(xo) - 1, half, 2 * dpr, half);
    }
  }

  private sized(): boolean {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    return (
      this.canvas.width === Math.max(1, Math.round(this.cssWidth * dpr)) &&
      this.canvas.height === Math.max(1, Math.round(this.cssHeight * dpr))
    );
  }

  /**
   * Fills one row: column x shows the cycle of frame frameOf(x); runs of columns with the
   * same cycle are one rectangle.
   */
  private fillRow(
    ctx: CanvasRenderingContext2D,
    width: number,
    y: number,
    h: number,
    frameOf: (x: number) => number,
  ): void {
    const cycles = this.analysis?.cycles ?? [];
    let runStart = 0;
    let runCycle = -2;
    for (let x = 0; x <= width; x++) {
      const c = x < width ? cycleIndex(cycles, frameOf(x)) : -2;
      if (c === runCycle) continue;
      if (runCycle >= 0) {
        const cycle = cycles[runCycle];
        ctx.fillStyle = cycle.general ? cssColor('cycleGeneral') : cssColor('cycleSpecial');
        ctx.globalAlpha = runCycle % 2 === 0 ? 1 : 0.7;
        ctx.fillRect(runStart, y, x - runStart, h);
      }
      runStart = x;
      runCycle = c;
    }
    ctx.globalAlpha = 1;
  }

  private drawStatic(width: number, height: number): void {
    this.dirty = false;
    this.cache.width = width;
    this.cache.height = height;
    const ctx = this.cache.getContext('2d');
    if (!ctx) return;
    const half = height / 2;
    const gap = Math.max(1, Math.round(height * 0.06));
    ctx.fillStyle = '#15171b';
    ctx.fillRect(0, 0, width, height);
    const nIn = this.framesIn;
    // Source row: cycles, alternating shade so neighbours are told apart.
    if (nIn > 0)
      this.fillRow(ctx, width, 0, half - gap, (x) =>
        Math.round((x / Math.max(1, width - 1)) * (nIn - 1)),
      );
    const result = this.result;
    if (result) {
      const map = result.report.frameMap;
      const nOut = result.report.framesOut;
      if (nOut > 0) {
        this.fillRow(ctx, width, half, half, (x) => {
          const f = Math.round((x / Math.max(1, width - 1)) * (nOut - 1));
          return map[f] ?? f;
        });
      }
      for (const s of result.report.splices) {
        const len = s.sourceEnd - s.sourceStart;
        if (s.kind === 'deleted') {
          ctx.fillStyle = cssColor('deleted');
          if (nIn > 1) {
            const x0 = (s.sourceStart / (nIn - 1)) * width;
            ctx.fillRect(x0, 0, Math.max(2, (len / (nIn - 1)) * width), half - gap);
          }
          if (nOut > 1) ctx.fillRect((s.outputFrame / (nOut - 1)) * width - 1, half, 3, half);
        } else if (nOut > 1) {
          ctx.fillStyle = cssColor('inserted');
          ctx.fillRect(
            (s.outputFrame / (nOut - 1)) * width,
            half,
            Math.max(2, (len / (nOut - 1)) * width),
            half,
          );
        }
      }
      // Steps the edit stretched or squeezed beyond the band: where to look, or to ease the drag.
      const strip = Math.max(2, Math.round(half * 0.25));
      ctx.fillStyle = cssColor('offStride');
      for (const c of result.report.metrics.output?.cycleSpeeds ?? []) {
        if (inSpeedBand(c.ratio) || nOut < 2) continue;
        const x0 = (c.outputStart / (nOut - 1)) * width;
        const x1 = (c.outputEnd / (nOut - 1)) * width;
        ctx.fillRect(x0, height - strip, Math.max(2, x1 - x0), strip);
      }
    }
  }
}
