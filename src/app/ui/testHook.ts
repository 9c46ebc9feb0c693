/**
 * `window.__editor`: read-only state for Playwright and the browser benchmark (excalidraw's
 * `window.h`). Installed only when the build mode is not 'production'.
 */
import type { EditorStore } from '../state/store';
import type { EditorSnapshot } from '../state/types';
import type { Viewer } from '../scene/viewer';
import { COLORS } from '../scene/colors';

interface Move {
  /** The pointer event's timeStamp (performance.now clock): when the hand moved. */
  readonly at: number;
  /** When its dragTo had updated the document. */
  readonly handled: number;
  /** When the recompute containing it read the document, and when its result was stored. */
  docAt: number;
  resultAt: number;
}

/** Where a move's latency goes, ms per move (all on the performance.now clock). */
export interface LatencyStages {
  /** Event timeStamp → its handler ran (input queueing on a busy main thread). */
  readonly input: number[];
  /** Handled → the recompute read the document (waiting for the one in flight). */
  readonly queue: number[];
  /** Document read → result in the store (worker round trip + edit + transfer). */
  readonly compute: number[];
  /** Result stored → drawn (waiting for the next animation frame + the frame's work). */
  readonly draw: number[];
  /** Drawn → the next animation frame (the compositor taking the frame). */
  readonly present: number[];
}

/**
 * Pointer move → the frame showing its result (the benchmark's latency). A move is covered
 * by the first result whose recompute read the document after the move was handled
 * (timing.docAt); its latency ends at the animation frame after the render that drew that
 * result, i.e. once the drawn frame went to the compositor.
 */
export class LatencyProbe {
  /** Handled moves not yet in a result. */
  private pending: Move[] = [];
  /** Moves in the result that waits to be rendered. */
  private covered: Move[] = [];
  /** Pointer move → frame, ms. */
  readonly latencies: number[] = [];
  /** Engine-side applyEdit time per result, ms. */
  readonly recomputes: number[] = [];
  /** Per result (as recomputes): true for a drag preview (no output metrics). */
  readonly previews: boolean[] = [];
  /** Store-side request → result in the store (queueing + worker round trip + edit). */
  readonly requestToResult: number[] = [];
  /** Main-thread time of the frames that applied a result: view update + draw calls, ms. */
  readonly applyMs: number[] = [];
  readonly stages: LatencyStages = { input: [], queue: [], compute: [], draw: [], present: [] };

  constructor(viewer: Viewer) {
    viewer.onAfterRender(() => {
      if (this.covered.length === 0) return;
      const moves = this.covered;
      this.covered = [];
      this.applyMs.push(viewer.lastFrameMs);
      const drawnAt = performance.now();
      requestAnimationFrame(() => {
        const now = performance.now();
        const st = this.stages;
        for (const m of moves) {
          this.latencies.push(now - m.at);
          st.input.push(m.handled - m.at);
          st.queue.push(m.docAt - m.handled);
          st.compute.push(m.resultAt - m.docAt);
          st.draw.push(drawnAt - m.resultAt);
          st.present.push(now - drawnAt);
        }
      });
    });
  }

  moved(timeStamp: number): void {
    this.pending.push({ at: timeStamp, handled: performance.now(), docAt: 0, resultAt: 0 });
  }

  /** A new result is in the store, computed from the document as it was at `docAt`. */
  resultArrived(docAt: number, editMs: number, requestToResultMs: number, preview = false): void {
    if (this.pending.length === 0) return;
    const keep: Move[] = [];
    const now = performance.now();
    for (const m of this.pending) {
      if (m.handled > docAt) {
        keep.push(m);
        continue;
      }
      m.docAt = docAt;
      m.resultAt = now;
      this.covered.push(m);
    }
    this.pending = keep;
    this.recomputes.push(editMs);
    this.previews.push(preview);
    this.requestToResult.push(requestToResultMs);
  }

  reset(): void {
    this.pending = [];
    this.covered = [];
    this.latencies.length = 0;
    this.recomputes.length = 0;
    this.previews.length = 0;
    this.requestToResult.length = 0;
    this.applyMs.length = 0;
    for (const list of Object.values(this.stages) as number[][]) list.length = 0;
  }
}

export interface EditorHook {
  getState(): EditorSnapshot & { renderCount: number };
  idle(): Promise<void>;
  glInfo(): { webgl2: boolean; renderer: string; vendor: string };
  /** Renders, then counts canvas pixels within `tolerance` of a colour (default: bone). */
  /** Pixels of a colour in the drawn frame; `half`: only the left or right half of it. */
  countPixels(hex?: number, tolerance?: number, half?: 'left' | 'right'): number;
  /** Page CSS px of a handle or a skeleton node (joints first, then End Sites). */
  project(kind: 'handle' | 'node', index: number): { x: number; y: number } | null;
  perf(): {
    latencies: number[];
    recomputes: number[];
    previews: boolean[];
    requestToResult: number[];
    applyMs: number[];
    stages: LatencyStages;
  };
  /** Camera position, and a reset of the view to the whole path. */
  camera(): [number, number, number];
  frameAll(): void;
  debugScene(): ReturnType<Viewer['describe']>;
  resetPerf(): void;
  colors: typeof COLORS;
}

declare global {
  interface Window {
    __editor?: EditorHook;
  }
}

export function installTestHook(store: EditorStore, viewer: Viewer, latency: LatencyProbe): void {
  if (import.meta.env.MODE === 'production') return;
  const hook: EditorHook = {
    getState: () =>
      JSON.parse(
        JSON.stringify({ ...store.getState().snapshot(), renderCount: viewer.renderCount }),
      ),
    idle: () => store.getState().idle(),
    glInfo() {
      const gl = viewer.renderer.getContext();
      const info = gl.getExtension('WEBGL_debug_renderer_info');
      return {
        webgl2:
          typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext,
        renderer: String(
          info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
        ),
        vendor: String(
          info ? gl.getParameter(info.UNMASKED_VENDOR_WEBGL) : gl.getParameter(gl.VENDOR),
        ),
      };
    },
    countPixels(hex = COLORS.bone, tolerance = 10, half) {
      viewer.render();
      const gl = viewer.renderer.getContext();
      const w = gl.drawingBufferWidth;
      const h = gl.drawingBufferHeight;
      const pixels = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      const r = (hex >> 16) & 255,
        g = (hex >> 8) & 255,
        b = hex & 255;
      const x0 = half === 'right' ? w >> 1 : 0;
      const x1 = half === 'left' ? w >> 1 : w;
      let n = 0;
      for (let i = 0; i < pixels.length; i += 4) {
        const x = (i >> 2) % w;
        if (x < x0 || x >= x1) continue;
        if (
          Math.abs(pixels[i] - r) <= tolerance &&
          Math.abs(pixels[i + 1] - g) <= tolerance &&
          Math.abs(pixels[i + 2] - b) <= tolerance
        )
          n++;
      }
      return n;
    },
    project(kind, index) {
      const p = viewer.project(kind, index);
      if (!p) return null;
      const rect = viewer.canvas.getBoundingClientRect();
      return { x: rect.left + p.x, y: rect.top + p.y };
    },
    perf: () => ({
      latencies: [...latency.latencies],
      recomputes: [...latency.recomputes],
      previews: [...latency.previews],
      requestToResult: [...latency.requestToResult],
      applyMs: [...latency.applyMs],
      stages: structuredClone(latency.stages),
    }),
    resetPerf: () => latency.reset(),
    camera: () => viewer.camera.position.toArray() as [number, number, number],
    frameAll: () => viewer.frameAll(),
    debugScene: () => viewer.describe(),
    colors: COLORS,
  };
  window.__editor = hook;
}
