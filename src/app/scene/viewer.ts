/**
 * The three.js view: renderer, camera, orbit controls, ground grid, skeleton(s) and path
 * overlays. It knows nothing about the store: main.ts pushes state in through the set*
 * methods and calls `invalidate()`; a frame is rendered only when something changed
 * (react-three-fiber's "demand" frameloop).
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import type { Analysis } from '../../core/analysis/types';
import type { AnyEditResult } from '../../core/edit/types';
import type { FootJoints } from '../../core/gait/types';
import type { Motion } from '../../core/motion/types';
import { COLORS } from './colors';
import { plantedFrames } from './footprints';
import { FramePositions } from './framePositions';
import { LAYER_COMPARE, LAYER_MAIN, onLayer } from './layers';
import { PathView, type FootprintPlacement } from './pathView';
import { SkeletonView } from './skeletonView';

const _v = new THREE.Vector3();
const _w = new THREE.Vector3();
const _ndc = new THREE.Vector2();
const _plane = new THREE.Plane(new THREE.Vector3(0, 1, 0), 0);
const _ray = new THREE.Raycaster();
const _box = new THREE.Box3();
const _size = new THREE.Vector2();

/** After a drag on a CPU rasteriser, full resolution returns this long after it ends (ms). */
const RESTORE_RESOLUTION_MS = 800;

export interface ScreenPoint {
  x: number;
  y: number;
}

/** Node index (into FramePositions' buffer) of a foot's ankle and its toe or toe End Site. */
function footNodes(foot: FootJoints, jointCount: number): [number, number] {
  const toe = foot.toe >= 0 ? foot.toe : foot.toeEnd >= 0 ? jointCount + foot.toeEnd : foot.ankle;
  return [foot.ankle, toe];
}

/** A footprint at the middle frame of every planted run of a result's output. */
function printsOf(result: AnyEditResult, analysis: Analysis): FootprintPlacement[] {
  const prints: FootprintPlacement[] = [];
  if (!analysis.feet || !analysis.contacts) return prints;
  const probe = new FramePositions(result.motion);
  const J = result.motion.skeleton.joints.length;
  const feet = [analysis.feet.left, analysis.feet.right];
  const sides = [analysis.contacts.left, analysis.contacts.right];
  const map = result.report.frameMap;
  for (let s = 0; s < 2; s++) {
    const [ankle, toe] = footNodes(feet[s], J);
    for (const f of plantedFrames(sides[s].intervals, map, result.motion.frameCount)) {
      const p = probe.evaluate(f);
      prints.push(placement(p[ankle * 3], p[ankle * 3 + 2], p[toe * 3], p[toe * 3 + 2]));
    }
  }
  return prints;
}

function placement(ax: number, az: number, tx: number, tz: number): FootprintPlacement {
  const dx = tx - ax;
  const dz = tz - az;
  const len = Math.hypot(dx, dz);
  return { x: ax + dx * 0.4, z: az + dz * 0.4, yaw: Math.atan2(dx, dz), length: len * 1.5 };
}

/**
 * True when WebGL runs on a CPU rasteriser (SwiftShader, llvmpipe): there, 4× MSAA doubles
 * the cost of a frame (~55 → ~28 ms at 800×600 measured in headless Chromium), so the
 * editor drops it to stay responsive while dragging.
 */
function softwareRenderer(): boolean {
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    if (!gl) return false;
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|softpipe|software/i.test(name);
  } catch {
    return false;
  }
}

/**
 * A ground grid of `divisions`×`divisions` cells centred on the origin, drawn as thin flat
 * quads rather than GL lines: 1-px lines near the camera went missing in SwiftShader, and
 * quads also keep a visible width on high-DPI screens. Every 5th line is brighter.
 */
function groundGrid(divisions: number, cell: number): THREE.Mesh {
  const half = (divisions * cell) / 2;
  const lines = divisions + 1;
  const quads = lines * 2;
  const position = new Float32Array(quads * 4 * 3); // quads × 4 corners × xyz
  const color = new Float32Array(position.length);
  const index = new Uint32Array(quads * 6);
  const major = new THREE.Color(COLORS.gridMajor);
  const minor = new THREE.Color(COLORS.gridMinor);
  let q = 0;
  for (let family = 0; family < 2; family++) {
    for (let i = 0; i < lines; i++) {
      const isMajor = (i - Math.floor(divisions / 2)) % 5 === 0;
      const c = isMajor ? major : minor;
      const w = cell * (isMajor ? 0.012 : 0.007);
      const fixed = -half + i * cell;
      const corners = [
        [fixed - w, -half],
        [fixed + w, -half],
        [fixed + w, half],
        [fixed - w, half],
      ];
      for (let k = 0; k < 4; k++) {
        const o = (q * 4 + k) * 3;
        const [u, v] = corners[k];
        position[o] = family === 0 ? u : v;
        position[o + 1] = 0;
        position[o + 2] = family === 0 ? v : u;
        color[o] = c.r;
        color[o + 1] = c.g;
        color[o + 2] = c.b;
      }
      index.set([q * 4, q * 4 + 1, q * 4 + 2, q * 4, q * 4 + 2, q * 4 + 3], q * 6);
      q++;
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(position, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(color, 3));
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  const grid = new THREE.Mesh(
    geometry,
    new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide }),
  );
  grid.name = 'grid';
  return grid;
}

export class Viewer {
  readonly canvas: HTMLCanvasElement;
  readonly renderer: THREE.WebGLRenderer;
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  private readonly scene = new THREE.Scene();
  private readonly container: HTMLElement;
  private grid: THREE.Mesh | null = null;
  private readonly path = new PathView();
  private skeleton: SkeletonView | null = null;
  private ghost: SkeletonView | null = null;
  private sourceMotion: Motion | null = null;
  private outputFrames: FramePositions | null = null;
  private compareFrames: FramePositions | null = null;
  private groundY = 0;
  private legLength = 1;
  private frame = 0;
  private follow = false;
  private readonly followAnchor = new THREE.Vector3();
  private followValid = false;
  private frameRequested = false;
  private frameId = 0;
  private lastRenderAt = -Infinity;
  /** Split compare view asked for (drawn only while there is a compare result). */
  private split = false;
  /** The compare result's footprints (shown in the split view's right half). */
  private comparePrints: FootprintPlacement[] = [];
  /** Left edge (CSS px) of the half a pointer press landed in, kept until it is released. */
  private pointerHalf: number | null = null;
  private readonly afterRender: ((time: number) => void)[] = [];
  private readonly beforeRender: (() => void)[] = [];
  /** WebGL runs on a CPU rasteriser (SwiftShader, llvmpipe): every frame costs CPU. */
  readonly software: boolean;
  private readonly basePixelRatio: number;
  /** Drawing at half resolution (a drag on a CPU rasteriser, and a moment after it). */
  private lowRes = false;
  private restoreTimer = 0;
  /** Frames rendered since start (tests and the benchmark read it). */
  renderCount = 0;
  /** Main-thread ms of the last frame: before-render callbacks (state → view) + draw calls. */
  lastFrameMs = 0;

  /** antialias: force MSAA on or off; default on, except on a CPU rasteriser. */
  constructor(container: HTMLElement, options: { antialias?: boolean } = {}) {
    this.container = container;
    this.software = softwareRenderer();
    this.renderer = new THREE.WebGLRenderer({
      antialias: options.antialias ?? !this.software,
      powerPreference: 'high-performance',
    });
    this.basePixelRatio = Math.min(window.devicePixelRatio || 1, 2);
    this.renderer.setPixelRatio(this.basePixelRatio);
    this.renderer.setClearColor(COLORS.background);
    this.canvas = this.renderer.domElement;
    this.canvas.dataset.testid = 'viewport';
    container.appendChild(this.canvas);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.1, 10000);
    this.camera.position.set(40, 30, 60);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => this.invalidate());

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(0.5, 1, 0.8);
    this.scene.add(sun);
    this.scene.add(this.path.group);

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  /** Schedules one render on the next animation frame (coalesced). */
  invalidate(): void {
    if (this.frameRequested) return;
    this.frameRequested = true;
    this.frameId = requestAnimationFrame((time) => {
      this.frameRequested = false;
      this.render(time);
    });
  }

  /**
   * Renders at once instead of at the next animation frame. For a new edit result: on a CPU
   * rasteriser the GPU process then executes the draw calls while the page waits for its next
   * frame, instead of after it. Always at once, even just after another frame: deferring to the
   * next animation frame then (as this once did within 14 ms of the last frame) cost 50–80 ms
   * in a fifth of the drag's results, the rAF waiting for the slow compositor (browser bench,
   * move→frame p95 192–208 → 141–189 ms).
   */
  renderNow(): void {
    if (this.frameRequested) {
      cancelAnimationFrame(this.frameId);
      this.frameRequested = false;
    }
    this.render();
  }

  /** Renders now (also used by the test hook before reading pixels). */
  render(time = performance.now()): void {
    const t0 = performance.now();
    for (const callback of this.beforeRender) callback();
    if (this.splitShown()) this.renderSplit();
    else {
      this.camera.layers.enableAll();
      this.renderer.render(this.scene, this.camera);
    }
    this.lastRenderAt = performance.now();
    this.lastFrameMs = this.lastRenderAt - t0;
    this.renderCount++;
    for (const callback of this.afterRender) callback(time);
  }

  /**
   * Split compare view: the document's method on the left half, the compare method on the
   * right, one camera (each half has the half's aspect), the shared objects in both.
   */
  setSplit(on: boolean): void {
    if (on === this.split) return;
    this.split = on;
    this.updateAspect();
    this.path.setComparePrints(this.comparePrints, this.splitShown());
    this.invalidate();
  }

  /** True while the view is split (asked for, and a compare result is shown). */
  splitShown(): boolean {
    return this.split && this.compareFrames !== null;
  }

  private renderSplit(): void {
    const { width, height } = this.renderer.getSize(_size);
    const half = Math.floor(width / 2);
    const r = this.renderer;
    r.setScissorTest(true);
    for (const [x, w, layer] of [
      [0, half, LAYER_MAIN],
      [half, width - half, LAYER_COMPARE],
    ]) {
      r.setViewport(x, 0, w, height);
      r.setScissor(x, 0, w, height);
      this.camera.layers.set(0);
      this.camera.layers.enable(layer);
      r.render(this.scene, this.camera);
    }
    r.setScissorTest(false);
    r.setViewport(0, 0, width, height);
  }

  private updateAspect(): void {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.camera.aspect = (this.splitShown() ? Math.floor(width / 2) : width) / height;
    this.camera.updateProjectionMatrix();
  }

  /**
   * The half of the split view a pointer press at canvas x landed in: picking and ground hits
   * use it until `null` (the release), so a drag crossing the middle does not jump.
   */
  holdPointerHalf(x: number | null): void {
    this.pointerHalf = x === null ? null : this.halfAt(x).left;
  }

  /** The viewport (CSS px, left edge and width) holding canvas x. */
  private halfAt(x: number): { left: number; width: number } {
    const width = Math.max(1, this.container.clientWidth);
    if (!this.splitShown()) return { left: 0, width };
    const half = Math.floor(width / 2);
    const left = this.pointerHalf ?? (x < half ? 0 : half);
    return { left, width: left === 0 ? half : width - half };
  }

  /** Runs right before each render: where the owner pushes its state into the view. */
  onBeforeRender(callback: () => void): void {
    this.beforeRender.push(callback);
  }

  onAfterRender(callback: (time: number) => void): void {
    this.afterRender.push(callback);
  }

  /**
   * While a handle is dragged on a CPU rasteriser, draw at half resolution (a quarter of the
   * pixels) so the frames keep up with the pointer. Full resolution returns
   * RESTORE_RESOLUTION_MS after the drag, not at pointer-up: resizing a WebGL canvas is a
   * synchronous reallocation (~85 ms on SwiftShader at 810×584), which at pointer-up would
   * block the drag's final result; a drag started meanwhile keeps the low resolution.
   */
  setInteractive(on: boolean): void {
    if (!this.software) return;
    if (on) {
      window.clearTimeout(this.restoreTimer);
      this.restoreTimer = 0;
      if (!this.lowRes) this.setLowResolution(true);
    } else if (this.lowRes && this.restoreTimer === 0) {
      this.restoreTimer = window.setTimeout(() => {
        this.restoreTimer = 0;
        this.setLowResolution(false);
      }, RESTORE_RESOLUTION_MS);
    }
  }

  /** One drawing-buffer resize (setPixelRatio then setSize would resize the canvas twice). */
  private setLowResolution(on: boolean): void {
    this.lowRes = on;
    this.renderer.setDrawingBufferSize(
      Math.max(1, this.container.clientWidth),
      Math.max(1, this.container.clientHeight),
      on ? this.basePixelRatio * 0.5 : this.basePixelRatio,
    );
    this.invalidate();
  }

  private resize(): void {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, true);
    this.updateAspect();
    this.invalidate();
  }

  /** A new source clip: skeleton, grid, original path and prints; frames the whole path. */
  setClip(motion: Motion, analysis: Analysis | null): void {
    this.skeleton?.dispose();
    this.ghost?.dispose();
    if (this.skeleton) this.scene.remove(this.skeleton.group);
    if (this.ghost) this.scene.remove(this.ghost.group);
    this.sourceMotion = motion;
    this.legLength =
      analysis && analysis.legLength > 0 ? analysis.legLength : this.estimateSize(motion);
    this.groundY = analysis?.contacts?.groundY ?? 0;
    const J = motion.skeleton.joints.length;
    const feetNodes = new Set<number>();
    if (analysis?.feet) {
      for (const foot of [analysis.feet.left, analysis.feet.right]) {
        feetNodes.add(foot.ankle);
        if (foot.toe >= 0) feetNodes.add(foot.toe);
        if (foot.toeEnd >= 0) feetNodes.add(J + foot.toeEnd);
      }
    }
    const style = { jointRadius: this.legLength * 0.035, boneRadius: this.legLength * 0.016 };
    this.skeleton = new SkeletonView(motion.skeleton, feetNodes, { ...style, ghost: false });
    this.ghost = new SkeletonView(motion.skeleton, feetNodes, { ...style, ghost: true });
    onLayer(this.skeleton.group, LAYER_MAIN);
    onLayer(this.ghost.group, LAYER_COMPARE);
    this.ghost.group.visible = false;
    this.scene.add(this.skeleton.group, this.ghost.group);
    this.path.setStyle({ groundY: this.groundY, legLength: this.legLength });
    this.outputFrames = new FramePositions(motion);
    this.compareFrames = null;
    this.setAnalysis(analysis);
    this.followValid = false;
    this.frameAll();
  }

  /** Size guess for a clip without analysis: the span of frame 0. */
  private estimateSize(motion: Motion): number {
    const p = new FramePositions(motion).evaluate(0);
    _box.makeEmpty();
    for (let i = 0; i < p.length; i += 3) _box.expandByPoint(_v.set(p[i], p[i + 1], p[i + 2]));
    return Math.max(1e-3, (_box.max.y - _box.min.y) * 0.5);
  }

  /** The analysis of the source: original path, grid, original footprints. */
  setAnalysis(analysis: Analysis | null): void {
    this.analysis = analysis;
    if (analysis === null || this.sourceMotion === null) {
      this.path.setOriginalPath([], 0);
      return;
    }
    const points = analysis.path.points;
    this.path.setOriginalPath(points, points.length / 2);
    this.rebuildGrid(points);
    this.originalPrints = [];
    if (analysis.feet && analysis.contacts) {
      const fp = analysis.footPositions;
      const F = analysis.motion.frameCount;
      const sides = [analysis.contacts.left, analysis.contacts.right];
      for (let s = 0; s < 2; s++) {
        for (const f of plantedFrames(sides[s].intervals, null, F)) {
          const a = (f * 4 + s * 2) * 3;
          const t = (f * 4 + s * 2 + 1) * 3;
          this.originalPrints.push(placement(fp[a], fp[a + 2], fp[t], fp[t + 2]));
        }
      }
    }
    this.path.setFootprints(this.originalPrints, this.editedPrints);
  }

  private analysis: Analysis | null = null;
  private originalPrints: FootprintPlacement[] = [];
  private editedPrints: FootprintPlacement[] = [];

  private rebuildGrid(points: ArrayLike<number>): void {
    if (this.grid) {
      this.scene.remove(this.grid);
      this.grid.geometry.dispose();
      (this.grid.material as THREE.Material).dispose();
    }
    let minX = Infinity,
      maxX = -Infinity,
      minZ = Infinity,
      maxZ = -Infinity;
    for (let i = 0; i < points.length; i += 2) {
      minX = Math.min(minX, points[i]);
      maxX = Math.max(maxX, points[i]);
      minZ = Math.min(minZ, points[i + 1]);
      maxZ = Math.max(maxZ, points[i + 1]);
    }
    if (!Number.isFinite(minX)) minX = maxX = minZ = maxZ = 0;
    const cmPerUnit =
      this.analysis?.cmPerUnit && this.analysis.cmPerUnit > 0 ? this.analysis.cmPerUnit : 100;
    const cell = 100 / cmPerUnit; // one metre
    // Generous: edited paths usually reach past the original one.
    const span = Math.max(maxX - minX, maxZ - minZ) * 2 + this.legLength * 10;
    const divisions = Math.min(160, Math.max(4, Math.ceil(span / cell)));
    this.grid = groundGrid(divisions, cell);
    this.grid.position.set(
      Math.round((minX + maxX) / 2 / cell) * cell,
      this.groundY - this.legLength * 0.002,
      Math.round((minZ + maxZ) / 2 / cell) * cell,
    );
    this.scene.add(this.grid);
  }

  /** The edited result (and optional compare result as a ghost). */
  setResult(result: AnyEditResult | null, compare: AnyEditResult | null): void {
    const analysis = this.analysis;
    if (result === null || analysis === null) {
      this.path.setEditedPath(null, 0, null, 0);
      this.path.setSplices([], [], null, []);
      this.editedPrints = [];
      this.path.setFootprints(this.originalPrints, this.editedPrints);
      if (this.sourceMotion) this.outputFrames = new FramePositions(this.sourceMotion);
      this.setCompare(null);
      return;
    }
    this.outputFrames = new FramePositions(result.motion);
    const rootPath = result.rootPath;
    this.path.setEditedPath(
      rootPath,
      rootPath.length / 2,
      result.editedCurve,
      result.editedCurve.length / 2,
    );
    const deleted: [number, number][] = [];
    const inserted: [number, number][] = [];
    for (const splice of result.report.splices) {
      if (splice.kind === 'deleted') deleted.push([splice.sourceStart, splice.sourceEnd]);
      else
        inserted.push([
          splice.outputFrame,
          splice.outputFrame + (splice.sourceEnd - splice.sourceStart),
        ]);
    }
    this.path.setSplices(analysis.path.points, deleted, rootPath, inserted);
    this.editedPrints = printsOf(result, analysis);
    this.path.setFootprints(this.originalPrints, this.editedPrints);
    this.setCompare(compare);
  }

  private setCompare(compare: AnyEditResult | null): void {
    const wasSplit = this.splitShown();
    this.compareFrames = compare ? new FramePositions(compare.motion) : null;
    if (this.splitShown() !== wasSplit) this.updateAspect();
    this.comparePrints = compare && this.analysis ? printsOf(compare, this.analysis) : [];
    this.path.setComparePrints(this.comparePrints, this.splitShown());
    if (this.ghost) this.ghost.group.visible = compare !== null;
    this.path.setComparePath(
      compare ? compare.rootPath : null,
      compare ? compare.rootPath.length / 2 : 0,
    );
  }

  setHandles(
    handles: ArrayLike<number> | null,
    original: ArrayLike<number> | null,
    hover: number,
    dragged: number,
    tension = 0,
  ): void {
    this.path.setHandles(handles, original, hover, dragged, tension);
  }

  /** Shows output frame `frame` (and the ghost at the same fraction of its own clip). */
  setFrame(frame: number): void {
    this.frame = frame;
    const frames = this.outputFrames;
    if (!frames || !this.skeleton) return;
    const positions = frames.evaluate(frame);
    this.skeleton.setPose(positions);
    if (this.compareFrames && this.ghost) {
      const n = frames.frameCount;
      const m = this.compareFrames.frameCount;
      const g = n > 1 ? Math.round((frame * (m - 1)) / (n - 1)) : 0;
      this.ghost.setPose(this.compareFrames.evaluate(g));
    }
    if (this.follow) this.followCharacter(positions);
  }

  setFollow(on: boolean): void {
    this.follow = on;
    this.followValid = false;
    if (on && this.outputFrames) this.followCharacter(this.outputFrames.evaluate(this.frame));
  }

  /** Moves camera and target by the root's horizontal travel since the last frame. */
  private followCharacter(positions: Float64Array): void {
    const root = this.analysis?.motionRoot ?? 0;
    _v.set(positions[root * 3], this.groundY, positions[root * 3 + 2]);
    if (this.followValid) {
      _w.subVectors(_v, this.followAnchor);
      this.camera.position.add(_w);
      this.controls.target.add(_w);
      this.controls.update();
    }
    this.followAnchor.copy(_v);
    this.followValid = true;
  }

  /** Puts the character in the middle of the view at a comfortable distance. */
  frameCharacter(): void {
    if (!this.outputFrames) return;
    const p = this.outputFrames.evaluate(this.frame);
    _box.makeEmpty();
    for (let i = 0; i < p.length; i += 3) _box.expandByPoint(_v.set(p[i], p[i + 1], p[i + 2]));
    this.fitBox(_box, 1.1);
  }

  /** The whole original path plus the character. */
  frameAll(): void {
    _box.makeEmpty();
    const points = this.analysis?.path.points;
    if (points) {
      for (let i = 0; i < points.length; i += 2)
        _box.expandByPoint(_v.set(points[i], this.groundY, points[i + 1]));
    }
    if (this.outputFrames) {
      const p = this.outputFrames.evaluate(this.frame);
      for (let i = 0; i < p.length; i += 3) _box.expandByPoint(_v.set(p[i], p[i + 1], p[i + 2]));
    }
    if (!_box.isEmpty()) this.fitBox(_box, 0.85);
  }

  private fitBox(box: THREE.Box3, margin: number): void {
    const center = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, this.legLength);
    // The narrower of the vertical and horizontal field of view: a tall viewport (a split half,
    // a narrow window) would otherwise cut the sides off.
    const vertical = (this.camera.fov * Math.PI) / 180;
    const horizontal = 2 * Math.atan(Math.tan(vertical / 2) * this.camera.aspect);
    const fov = Math.min(vertical, horizontal);
    const distance = (radius / Math.sin(fov / 2)) * margin;
    // View from the front-right and above, looking down ~35°.
    const dir = new THREE.Vector3(0.55, 0.62, 0.85).normalize();
    this.controls.target.copy(center);
    this.camera.position.copy(center).addScaledVector(dir, distance);
    this.camera.near = Math.max(distance / 1000, 1e-3);
    this.camera.far = distance * 20;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.followValid = false;
    this.invalidate();
  }

  /**
   * CSS px of a world point relative to the canvas, in the viewport holding canvas x `atX`
   * (the left half when split); null when behind the camera.
   */
  projectWorld(out: ScreenPoint, point: THREE.Vector3, atX = 0): ScreenPoint | null {
    _v.copy(point).project(this.camera);
    if (_v.z > 1 || _v.z < -1) return null;
    const rect = this.canvas.getBoundingClientRect();
    const view = this.halfAt(atX);
    out.x = view.left + ((_v.x + 1) / 2) * view.width;
    out.y = ((1 - _v.y) / 2) * rect.height;
    return out;
  }

  /** Handle under canvas CSS px (x, y): nearest projected centre within its radius + 6 px. */
  pickHandle(x: number, y: number): number {
    const n = this.path.handleTotal;
    let best = -1;
    let bestD = Infinity;
    const screen = { x: 0, y: 0 };
    for (let k = 0; k < n; k++) {
      if (!this.path.handleCenter(_w, k)) continue;
      if (!this.projectWorld(screen, _w, x)) continue;
      // On-screen radius: project a point one radius above the centre.
      const cx = screen.x,
        cy = screen.y;
      _w.y += this.path.handleRadius;
      if (!this.projectWorld(screen, _w, x)) continue;
      const r = Math.hypot(screen.x - cx, screen.y - cy) + 6;
      const d = Math.hypot(x - cx, y - cy);
      if (d <= r && d < bestD) {
        bestD = d;
        best = k;
      }
    }
    return best;
  }

  /** Ground-plane point (y = ground) under canvas CSS px; false when the ray misses it. */
  groundAt(out: { x: number; z: number }, x: number, y: number): boolean {
    const rect = this.canvas.getBoundingClientRect();
    const view = this.halfAt(x);
    _ndc.set(((x - view.left) / view.width) * 2 - 1, -(y / rect.height) * 2 + 1);
    _ray.setFromCamera(_ndc, this.camera);
    _plane.constant = -this.groundY;
    if (_ray.ray.intersectPlane(_plane, _v) === null) return false;
    // Reject hits near the horizon: a tiny pointer move would fling the handle away.
    if (_v.distanceTo(this.camera.position) > this.camera.far * 0.5) return false;
    out.x = _v.x;
    out.z = _v.z;
    return true;
  }

  /** Screen position (canvas CSS px) of a handle or a node of the drawn skeleton. */
  project(kind: 'handle' | 'node', index: number): ScreenPoint | null {
    if (kind === 'handle') {
      if (!this.path.handleCenter(_w, index)) return null;
      return this.projectWorld({ x: 0, y: 0 }, _w.clone());
    }
    if (!this.outputFrames) return null;
    const p = this.outputFrames.evaluate(this.frame);
    if (index < 0 || index * 3 >= p.length) return null;
    return this.projectWorld(
      { x: 0, y: 0 },
      new THREE.Vector3(p[index * 3], p[index * 3 + 1], p[index * 3 + 2]),
    );
  }

  /** Plain facts about the view for tests: grid placement and scale, camera. */
  describe(): {
    grid: number[] | null;
    legLength: number;
    groundY: number;
    camera: number[];
    target: number[];
    /** Footprints drawn: the edit's, and the compare method's (0 unless split). */
    prints: { edited: number; compare: number };
  } {
    const g = this.grid;
    return {
      grid: g
        ? [
            g.position.x,
            g.position.y,
            g.position.z,
            (g.geometry.boundingSphere ?? g.geometry.computeBoundingSphere(),
            g.geometry.boundingSphere!.radius),
          ]
        : null,
      legLength: this.legLength,
      groundY: this.groundY,
      camera: this.camera.position.toArray(),
      target: this.controls.target.toArray(),
      prints: {
        edited: this.editedPrints.length,
        compare: this.splitShown() ? this.comparePrints.length : 0,
      },
    };
  }

  get ground(): number {
    return this.groundY;
  }
}
