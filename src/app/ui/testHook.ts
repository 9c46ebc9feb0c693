/**
 * `window.__editor`: read-only state for Playwright and the browser benchmark (excalidraw's
 * `window.h`). Installed only when the build mode is not 'production'.
 */
import type { EditorStore } from '../state/store';
import type { EditorSnapshot } from '../state/types';
import type { Viewer } from '../scene/viewer';
import { COLORS } from '../scene/colors';

/** Pointer move → first rendered frame showing its result (the benchmark's latency). */
export class LatencyProbe {
  /** Timestamps of applied moves not yet covered by a rendered result. */
  private pending: number[] = [];
  /** Moves covered by the result that is waiting to be rendered. */
  private covered: number[] = [];
  readonly latencies: number[] = [];
  readonly recomputes: number[] = [];
  /** Store-side request → result in the store (queueing + worker round trip + edit). */
  readonly requestToResult: number[] = [];

  constructor(store: EditorStore, viewer: Viewer) {
    viewer.onAfterRender(() => {
      if (this.covered.length === 0) return;
      const now = performance.now();
      for (const t of this.covered) this.latencies.push(now - t);
      this.covered = [];
    });
    void store;
  }

  moved(timeStamp: number): void {
    this.pending.push(timeStamp);
  }

  /** A new result is in the store; moves made before its edit started are in it. */
  resultArrived(editMs: number, requestToResultMs: number): void {
    if (this.pending.length === 0) return;
    this.requestToResult.push(requestToResultMs);
    const cutoff = performance.now() - editMs;
    const keep: number[] = [];
    for (const t of this.pending) (t <= cutoff ? this.covered : keep).push(t);
    this.pending = keep;
    this.recomputes.push(editMs);
  }

  reset(): void {
    this.pending = [];
    this.covered = [];
    this.latencies.length = 0;
    this.recomputes.length = 0;
    this.requestToResult.length = 0;
  }
}

export interface EditorHook {
  getState(): EditorSnapshot & { renderCount: number };
  idle(): Promise<void>;
  glInfo(): { webgl2: boolean; renderer: string; vendor: string };
  /** Renders, then counts canvas pixels within `tolerance` of a colour (default: bone). */
  countPixels(hex?: number, tolerance?: number): number;
  /** Page CSS px of a handle or a skeleton node (joints first, then End Sites). */
  project(kind: 'handle' | 'node', index: number): { x: number; y: number } | null;
  perf(): { latencies: number[]; recomputes: number[]; requestToResult: number[] };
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
    countPixels(hex = COLORS.bone, tolerance = 10) {
      viewer.render();
      const gl = viewer.renderer.getContext();
      const w = gl.drawingBufferWidth;
      const h = gl.drawingBufferHeight;
      const pixels = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      const r = (hex >> 16) & 255,
        g = (hex >> 8) & 255,
        b = hex & 255;
      let n = 0;
      for (let i = 0; i < pixels.length; i += 4) {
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
      requestToResult: [...latency.requestToResult],
    }),
    resetPerf: () => latency.reset(),
    camera: () => viewer.camera.position.toArray() as [number, number, number],
    frameAll: () => viewer.frameAll(),
    debugScene: () => viewer.describe(),
    colors: COLORS,
  };
  window.__editor = hook;
}
