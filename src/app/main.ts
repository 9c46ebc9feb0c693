/**
 * The editor page: creates the store and the view and wires them together. The store owns
 * every decision (what is loaded, the document, undo, recompute); this file only forwards
 * input to store actions and pushes store changes into the view, rendering on demand.
 */
import './styles.css';
import { writeBvh } from '../core/bvh/write';
import { DragController, type DragHost, type PointerInput } from './interaction/dragController';
import { commandFor } from './interaction/shortcuts';
import { exportGlb } from './scene/exportGlb';
import { Viewer } from './scene/viewer';
import { describeError } from './state/errors';
import {
  canRedo,
  canUndo,
  handlePositions,
  originalHandlePositions,
  sourceFrameAt,
} from './state/selectors';
import { createEditorStore } from './state/store';
import type { EditorState } from './state/types';
import { $, download, outputName, setText } from './ui/dom';
import { clipSummary } from './ui/format';
import { HelpOverlay } from './ui/help';
import { MessageArea } from './ui/messages';
import { MetricsPanel } from './ui/metrics';
import { wireFileInputs } from './ui/open';
import { bootstrap } from './persist/bootstrap';
import { openFile } from './persist/files';
import { createIndexedDbKeyValue } from './persist/kv';
import { shareUrl } from './persist/share';
import { SAMPLE_ID } from '../core/sample/walk';
import { canWalk } from '../core/edit/travel';
import { ParamPanel } from './ui/panel';
import { ProgressBar } from './ui/progress';
import { installTestHook, LatencyProbe } from './ui/testHook';
import { Timeline } from './ui/timeline';
import { createBrowserEngine } from './worker/browser';

// Short clips compute on the main thread; big files and long clips in a Web Worker.
const store = createEditorStore({ engine: createBrowserEngine() });
const actions = (): EditorState => store.getState();

// ---- view ----
// `?aa=1` / `?aa=0` forces antialiasing (e.g. for screenshots on a software renderer).
const aa = new URLSearchParams(location.search).get('aa');
const viewer = new Viewer($('.viewport'), aa === null ? {} : { antialias: aa === '1' });
const messages = new MessageArea(() => actions().clearStatus());
const progress = new ProgressBar();
const metrics = new MetricsPanel($('.metrics'));
const panel = new ParamPanel($('.panel'), {
  setMethod: (m) => actions().setMethod(m),
  setCompare: (m) => actions().setCompare(m),
  setCompareView: (v) => actions().setCompareView(v),
  setParams: (p) => actions().setParams(p),
  fitHandles: () => void actions().fitHandles(),
  walkInPlace: () => void actions().walkInPlace(),
});
const help = new HelpOverlay(() => toggleHelp(false));
const timeline = new Timeline($<HTMLCanvasElement>('.timeline-canvas'), (f) => {
  actions().setPlaying(false);
  actions().setPlayhead(f);
});
const latency = new LatencyProbe(viewer);

const clipName = $('.clip-name');
const clipMeta = $('.clip-meta');
const frameLabel = $('.frame-label');
const playButton = $('[data-action="play"]');
const followButton = $('[data-action="follow"]');
const undoButton = $<HTMLButtonElement>('[data-action="undo"]');
const redoButton = $<HTMLButtonElement>('[data-action="redo"]');
const speedSelect = $<HTMLSelectElement>('[data-testid="speed"]');
const loopBox = $<HTMLInputElement>('[data-testid="loop"]');
const splitLabels = $('.split-labels');
const splitMain = $('.split-main');
const splitCompare = $('.split-compare');

function toggleHelp(on?: boolean): void {
  const s = actions();
  const next = on ?? !s.prefs.panels.help;
  s.setPrefs({ panels: { ...s.prefs.panels, help: next } });
}

// ---- store → view (one listener, reference checks on the slices it draws) ----
let seen: Partial<{
  clip: EditorState['session']['clip'];
  analysis: EditorState['session']['analysis'];
  result: EditorState['session']['result'];
  compare: EditorState['session']['compareResult'];
  doc: EditorState['doc'];
  hover: number | null;
  drag: EditorState['session']['drag'];
  playhead: number;
  follow: boolean;
  handleAnalysis: EditorState['session']['analysis'];
}> = {};

/** During a drag, the metrics panel, timeline and frame label update at most this often (ms). */
const DRAG_PANELS_MS = 250;
let panelsResult: EditorState['session']['result'] | undefined;
let panelsAnalysis: EditorState['session']['analysis'] | undefined;
let panelsShownAt = -Infinity;
let panelsTimer = 0;

/** The results the viewer draws (it reads their channel data at every frame). */
let shown: EditorState['session']['result'][] = [];

/**
 * Results the viewer no longer draws go back to the store, which recycles their channel
 * buffers unless it keeps them (see EditorActions.releaseResult). The panels read only
 * reports, never channel data, so a stale panelsResult is safe.
 */
function releaseUnshown(...now: EditorState['session']['result'][]): void {
  const before = shown;
  shown = now;
  for (const result of before) {
    if (result !== null && !now.includes(result)) actions().releaseResult(result);
  }
}

function sync(s: EditorState): void {
  const { session, prefs, doc } = s;
  const clip = session.clip;
  if (clip !== seen.clip) {
    setText(clipName, clip ? clip.name : 'no clip');
    clipName.title = clip ? clip.name : '';
    setText(clipMeta, clip ? clipSummary(clip.frameCount, clip.fps, clip.duration) : '');
    if (clip) viewer.setClip(clip.motion, session.analysis);
    seen = { clip, analysis: session.analysis };
  } else if (session.analysis !== seen.analysis) {
    viewer.setAnalysis(session.analysis);
    seen.analysis = session.analysis;
    seen.result = undefined;
  }
  if (session.result !== seen.result || session.compareResult !== seen.compare) {
    viewer.setResult(session.result, session.compareResult);
    seen.result = session.result;
    seen.compare = session.compareResult;
    seen.playhead = undefined;
    releaseUnshown(session.result, session.compareResult);
  }
  viewer.setSplit(prefs.compareView === 'split');
  const split = viewer.splitShown();
  if (splitLabels.hidden === split) splitLabels.hidden = !split;
  if (split) {
    setText(splitMain, doc.method);
    setText(splitCompare, `${prefs.compare ?? ''} (compare)`);
  }
  if (
    doc !== seen.doc ||
    session.hover !== seen.hover ||
    session.drag !== seen.drag ||
    session.analysis !== seen.handleAnalysis
  ) {
    seen.handleAnalysis = session.analysis;
    const analysis = session.analysis;
    viewer.setHandles(
      handlePositions(s),
      originalHandlePositions(s),
      session.hover ?? -1,
      session.drag ? session.drag.index : -1,
      doc.params.tension,
    );
    panel.measuredLambda = analysis?.lambda ?? null;
    panel.canWalk = analysis !== null && canWalk(analysis);
    seen.doc = doc;
    seen.hover = session.hover;
    seen.drag = session.drag;
  }
  if (session.playhead !== seen.playhead) {
    viewer.setFrame(session.playhead);
    seen.playhead = session.playhead;
  }
  if (prefs.followCamera !== seen.follow) {
    viewer.setFollow(prefs.followCamera);
    followButton.classList.toggle('on', prefs.followCamera);
    seen.follow = prefs.followCamera;
  }
  const frames = session.result ? session.result.report.framesOut : (clip?.frameCount ?? 0);
  const source = sourceFrameAt(s);
  // The result-driven DOM (metrics tables, timeline strip, frame label) follows every result,
  // except during a drag: then at most every DRAG_PANELS_MS, so each drag frame only redraws
  // the 3D view (a DOM change costs a relayout + raster on a software compositor). The last
  // result of the drag shows at once when the drag ends.
  if (session.result !== panelsResult || session.analysis !== panelsAnalysis) {
    const now = performance.now();
    const wait = session.drag === null ? 0 : panelsShownAt + DRAG_PANELS_MS - now;
    if (wait <= 0) {
      panelsResult = session.result;
      panelsAnalysis = session.analysis;
      panelsShownAt = now;
      timeline.setData(session.analysis, session.result, clip?.frameCount ?? 0);
      metrics.show(session.result, session.analysis?.cmPerUnit ?? 1, session.timing.recomputeMs);
    } else if (panelsTimer === 0) {
      panelsTimer = window.setTimeout(() => {
        panelsTimer = 0;
        viewer.invalidate();
      }, wait);
    }
  }
  timeline.draw(session.playhead, source);
  const shownFrames = panelsResult ? panelsResult.report.framesOut : (clip?.frameCount ?? 0);
  setText(
    frameLabel,
    frames > 0
      ? `frame ${session.playhead + 1} / ${shownFrames} · source ${source + 1}`
      : 'no frames',
  );
  setText(playButton, session.playing ? 'Pause' : 'Play');
  undoButton.disabled = !canUndo(s);
  redoButton.disabled = !canRedo(s);
  if (speedSelect.value !== String(prefs.speed)) speedSelect.value = String(prefs.speed);
  loopBox.checked = prefs.loop;
  panel.sync(doc, prefs, clip !== null && clip.frameCount >= 2 && session.drag === null);
  messages.show(session.status);
  help.show(prefs.panels.help);
  playback(session.playing);
}
/**
 * On a CPU rasteriser a frame costs the compositor ~30–40 ms of one of the two cores (measured
 * in headless Chromium), the same cores the worker edits on. So during a drag, a handle move
 * made while its recompute is queued or running is drawn together with its result — one frame
 * per result instead of two — or after HANDLE_WAIT_MS if the result is slow.
 */
const HANDLE_WAIT_MS = 100;
let handleTimer = 0;

/** True when only the progress of a load changed: the bar updates itself, no frame needed. */
function onlyLoadingChanged(s: EditorState, prev: EditorState): boolean {
  if (s.session === prev.session || s.doc !== prev.doc || s.prefs !== prev.prefs) return false;
  if (s.history !== prev.history || s.baseline !== prev.baseline) return false;
  for (const key of Object.keys(s.session) as (keyof EditorState['session'])[]) {
    if (key !== 'loading' && s.session[key] !== prev.session[key]) return false;
  }
  return s.session.loading !== null && prev.session.loading !== null;
}

function handleMoveAwaitsResult(s: EditorState, prev: EditorState): boolean {
  if (!viewer.software || s.session.drag === null || prev.session.drag === null) return false;
  if (!s.session.busy || s.prefs !== prev.prefs || s.history !== prev.history) return false;
  if (s.session === prev.session) return true;
  // Only the document and the busy flag may have changed.
  for (const key of Object.keys(s.session) as (keyof EditorState['session'])[]) {
    if (key !== 'busy' && s.session[key] !== prev.session[key]) return false;
  }
  return true;
}

// Store changes only schedule a frame; the view pulls the state once per frame, right before
// rendering (react-three-fiber's demand loop). Many store updates per frame (dragTo, busy,
// result) cost one sync, and the work after a worker message runs in its own task.
viewer.onBeforeRender(() => sync(actions()));
// The progress bar follows the store directly: a parse step needs no 3D frame, and a slow
// frame (software GL) must not hold back the bar.
progress.show(actions().session.loading);
store.subscribe(
  (s) => s.session.loading,
  (loading) => progress.show(loading),
);
// The drag's drawing resolution changes in the task that starts or ends the drag, not inside
// the next frame: on a CPU rasteriser the canvas reallocation (15–38 ms) and that frame's
// render then stay two tasks instead of one long one (52–58 ms measured at drag start).
store.subscribe(
  (s) => s.session.drag !== null,
  (dragging) => viewer.setInteractive(dragging),
);
// Before the render subscription: a result drawn at once must already be in the probe.
store.subscribe(
  (s) => s.session.result,
  () => {
    const { timing: t, result } = actions().session;
    latency.resultArrived(t.docAt, t.editMs, t.recomputeMs, result?.report.metrics.output === null);
  },
);
store.subscribe((s, prev) => {
  if (onlyLoadingChanged(s, prev)) return;
  if (handleMoveAwaitsResult(s, prev)) {
    if (handleTimer === 0)
      handleTimer = window.setTimeout(() => {
        handleTimer = 0;
        viewer.invalidate();
      }, HANDLE_WAIT_MS);
    return;
  }
  if (handleTimer !== 0) {
    clearTimeout(handleTimer);
    handleTimer = 0;
  }
  // A drag's new result is drawn at once (see Viewer.renderNow); everything else next frame.
  if (s.session.drag !== null && s.session.result !== prev.session.result) viewer.renderNow();
  else viewer.invalidate();
});

// ---- playback: a loop only while playing ----
let playing = false;
let lastTick = 0;
function playback(on: boolean): void {
  if (on === playing) return;
  playing = on;
  if (!on) return;
  lastTick = performance.now();
  const loop = (time: number) => {
    if (!playing) return;
    const dt = Math.min(0.1, Math.max(0, (time - lastTick) / 1000));
    lastTick = time;
    actions().tick(dt);
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
}

// ---- pointer input → drag controller ----
const canvas = viewer.canvas;
const dragHost: DragHost = {
  pickHandle: (x, y) => viewer.pickHandle(x, y),
  groundAt: (out, x, y) => viewer.groundAt(out, x, y),
  handlePosition(out, index) {
    const h = handlePositions(actions());
    if (h === null || index < 0 || index * 2 >= h.length) return false;
    out.x = h[index * 2];
    out.z = h[index * 2 + 1];
    return true;
  },
  setHover: (index) => actions().setHover(index),
  beginDrag: (index) => actions().beginDrag(index),
  dragTo: (x, z) => actions().dragTo(x, z),
  endDrag: () => actions().endDrag(),
  cancelDrag: () => actions().cancelDrag(),
  setOrbitEnabled: (on) => {
    viewer.controls.enabled = on;
  },
  capturePointer: (id) => {
    try {
      canvas.setPointerCapture(id);
    } catch {
      // The pointer is already gone (released between down and capture): nothing to hold.
    }
  },
  releasePointer: (id) => {
    if (canvas.hasPointerCapture(id)) canvas.releasePointerCapture(id);
  },
  moved: (t) => latency.moved(t),
};
const drag = new DragController(dragHost);
const toInput = (e: PointerEvent): PointerInput => {
  const rect = canvas.getBoundingClientRect();
  return {
    pointerId: e.pointerId,
    x: e.clientX - rect.left,
    y: e.clientY - rect.top,
    button: e.button,
    timeStamp: e.timeStamp,
  };
};
// Capture phase on the canvas runs before OrbitControls' own listener, so a handle press
// never starts an orbit.
canvas.addEventListener(
  'pointerdown',
  (e) => {
    const input = toInput(e);
    viewer.holdPointerHalf(input.x); // split view: this press works in the half it hit
    if (drag.pointerDown(input)) {
      e.stopImmediatePropagation();
      e.preventDefault();
    }
  },
  { capture: true },
);
// A drag follows Chrome's pointerrawupdate where there is one: it reaches the page as the input
// arrives, while pointermove waits for the next animation frame (rAF-aligned input) — a frame
// or more of latency, several on a software compositor. Hover stays on pointermove.
const rawMoves = 'onpointerrawupdate' in window;
if (rawMoves) {
  canvas.addEventListener('pointerrawupdate', (e) => {
    if (drag.state.phase === 'dragging') drag.pointerMove(toInput(e as PointerEvent));
  });
}
canvas.addEventListener('pointermove', (e) => {
  if (rawMoves && drag.state.phase === 'dragging') return;
  // Coalesced events would only repeat work: the store recomputes once per frame anyway.
  drag.pointerMove(toInput(e));
});
canvas.addEventListener('pointerup', (e) => {
  drag.pointerUp(toInput(e));
  viewer.holdPointerHalf(null);
});
canvas.addEventListener('pointercancel', (e) => {
  drag.pointerCancel(toInput(e));
  viewer.holdPointerHalf(null);
});
canvas.addEventListener('pointerleave', () => drag.pointerLeave());

// ---- keyboard ----
window.addEventListener('keydown', (e) => {
  const command = commandFor(e);
  if (command === null) return;
  const target = e.target as HTMLElement | null;
  const typing =
    target !== null &&
    (target.tagName === 'INPUT' || target.tagName === 'SELECT' || target.tagName === 'TEXTAREA');
  if (typing && command !== 'cancel' && command !== 'undo' && command !== 'redo') return;
  const s = actions();
  switch (command) {
    case 'cancel':
      if (!drag.keyDown('Escape') && s.prefs.panels.help) toggleHelp(false);
      break;
    case 'togglePlay':
      s.togglePlay();
      break;
    case 'stepBack':
      s.step(-1);
      break;
    case 'stepForward':
      s.step(1);
      break;
    case 'home':
      s.setPlaying(false);
      s.setPlayhead(0);
      break;
    case 'end':
      s.setPlaying(false);
      s.setPlayhead(Number.MAX_SAFE_INTEGER);
      break;
    case 'undo':
      s.undo();
      break;
    case 'redo':
      s.redo();
      break;
    case 'help':
      toggleHelp();
      break;
    case 'frame':
      viewer.frameCharacter();
      break;
    case 'follow':
      s.setPrefs({ followCamera: !s.prefs.followCamera });
      break;
  }
  e.preventDefault();
});

// ---- buttons ----
async function copyLink(): Promise<void> {
  const s = actions();
  if (!s.session.clip) return;
  const link = shareUrl(s.doc, location.href);
  // Set before the clipboard's await so the e2e hook never reads the previous link.
  document.body.dataset.lastLink = link;
  let copied = false;
  try {
    await navigator.clipboard.writeText(link);
    copied = true;
  } catch {
    // Clipboard refused (no permission, insecure context): show the link to copy by hand.
  }
  const local =
    s.doc.source.kind === 'file'
      ? ' It names a local file: whoever opens it is asked for the same file.'
      : '';
  s.setStatus(
    'info',
    copied
      ? `Link copied (${link.length} characters).${local}`
      : `Copy this link (${link.length} characters): ${link}${local}`,
  );
}

async function exportAction(kind: 'bvh' | 'report' | 'glb'): Promise<void> {
  // The result of the current document, with its metrics (never a drag preview's).
  await actions().idle();
  const s = actions();
  const clip = s.session.clip;
  const result = s.session.result;
  if (!clip) return;
  try {
    if (kind === 'bvh') {
      const motion = result ? result.motion : clip.motion;
      download(
        outputName(clip.name, '-edited', 'bvh'),
        new Blob([writeBvh(motion)], { type: 'text/plain' }),
      );
    } else if (kind === 'report') {
      if (!result) throw new Error('no edit to report on');
      const body = JSON.stringify({ clip: clip.name, doc: s.doc, report: result.report }, null, 1);
      download(
        outputName(clip.name, '-report', 'json'),
        new Blob([body], { type: 'application/json' }),
      );
    } else {
      const motion = result ? result.motion : clip.motion;
      const metres = (s.session.analysis?.cmPerUnit ?? 100) / 100;
      const glb = await exportGlb(motion, metres, outputName(clip.name, '-edited', 'bvh'));
      download(
        outputName(clip.name, '-edited', 'glb'),
        new Blob([glb], { type: 'model/gltf-binary' }),
      );
    }
  } catch (error) {
    s.setStatus('error', `Export failed: ${describeError(error)}`);
  }
}

const buttons: Record<string, () => void> = {
  undo: () => actions().undo(),
  redo: () => actions().redo(),
  new: () => actions().newDocument(),
  revert: () => actions().revert(),
  'copy-link': () => void copyLink(),
  'export-bvh': () => void exportAction('bvh'),
  'export-report': () => void exportAction('report'),
  'export-glb': () => void exportAction('glb'),
  help: () => toggleHelp(),
  frame: () => viewer.frameCharacter(),
  follow: () => actions().setPrefs({ followCamera: !actions().prefs.followCamera }),
  play: () => actions().togglePlay(),
  'step-back': () => actions().step(-1),
  'step-forward': () => actions().step(1),
};
document.addEventListener('click', (e) => {
  const button = (e.target as HTMLElement | null)?.closest<HTMLElement>('[data-action]');
  const action = button?.dataset.action;
  if (action && buttons[action]) buttons[action]();
});
speedSelect.addEventListener('change', () => actions().setSpeed(Number(speedSelect.value)));
loopBox.addEventListener('change', () => actions().setLoop(loopBox.checked));

wireFileInputs($<HTMLInputElement>('[data-testid="file-input"]'), $('.drop-hint'), (file) => {
  void openFile(store, file);
});

// ---- start: a shared link or ?src= wins, else the autosave, else the sample ----
async function start(): Promise<void> {
  // createIndexedDbKeyValue opens lazily; a blocked database rejects later, and the
  // autosave then reports it as a warning.
  const kv = typeof indexedDB === 'undefined' ? null : createIndexedDbKeyValue();
  const boot = await bootstrap(store, { href: location.href, kv, sampleId: SAMPLE_ID });
  window.addEventListener('hashchange', () => void boot.openHref(location.href));
  if (kv === null)
    actions().setStatus('warning', 'This browser keeps no autosave here (no IndexedDB).');
}

installTestHook(store, viewer, latency);
void start();
