/**
 * Ground overlays: the original and the edited root path, the edited spline, the handles,
 * footprints (original and edited), and deleted / inserted cycles.
 */
import * as THREE from 'three';
import { CardinalSpline } from '../../core/math/spline';
import { COLORS } from './colors';
import { LAYER_COMPARE, LAYER_MAIN } from './layers';
import { Ribbon } from './ribbon';

const _matrix = new THREE.Matrix4();
const _position = new THREE.Vector3();
const _quat = new THREE.Quaternion();
const _scale = new THREE.Vector3();
const _color = new THREE.Color();
const _yAxis = new THREE.Vector3(0, 1, 0);
const _splinePoint = new Float64Array(2);

/** One footprint: centre (x, z) on the ground, heading angle about +Y, length. */
export interface FootprintPlacement {
  x: number;
  z: number;
  yaw: number;
  length: number;
}

/** An instanced set of flat boxes on the ground, growing as needed. */
class FootprintSet {
  mesh: THREE.InstancedMesh;
  private readonly material: THREE.MeshBasicMaterial;
  private readonly geometry = new THREE.BoxGeometry(1, 1, 1);

  /** layer: the three.js layer of the mesh, kept when it is rebuilt bigger. */
  constructor(
    color: number,
    opacity: number,
    private readonly layer = 0,
  ) {
    this.material = new THREE.MeshBasicMaterial({
      color,
      transparent: true,
      opacity,
      depthWrite: false,
    });
    this.mesh = this.make(16);
  }

  private make(capacity: number): THREE.InstancedMesh {
    const mesh = new THREE.InstancedMesh(this.geometry, this.material, capacity);
    mesh.frustumCulled = false;
    mesh.count = 0;
    mesh.renderOrder = 2;
    mesh.layers.set(this.layer);
    return mesh;
  }

  set(
    parent: THREE.Object3D,
    prints: readonly FootprintPlacement[],
    y: number,
    width: number,
    thickness: number,
  ): void {
    if (prints.length > this.mesh.instanceMatrix.count) {
      parent.remove(this.mesh);
      this.mesh.dispose();
      this.mesh = this.make(Math.ceil(prints.length * 1.5));
      parent.add(this.mesh);
    }
    for (let k = 0; k < prints.length; k++) {
      const p = prints[k];
      _position.set(p.x, y, p.z);
      _quat.setFromAxisAngle(_yAxis, p.yaw);
      _scale.set(width, thickness, Math.max(p.length, width));
      _matrix.compose(_position, _quat, _scale);
      this.mesh.setMatrixAt(k, _matrix);
    }
    this.mesh.count = prints.length;
    this.mesh.instanceMatrix.needsUpdate = true;
  }
}

export interface PathStyle {
  /** Ground height (clip units) and a scale: leg length in clip units. */
  readonly groundY: number;
  readonly legLength: number;
}

export class PathView {
  readonly group = new THREE.Group();
  private readonly originalPath = new Ribbon(COLORS.originalPath, 0.9, 1);
  private readonly editedPath = new Ribbon(COLORS.editedPath, 1, 3);
  private readonly editedCurve = new Ribbon(COLORS.editedCurve, 0.45, 2);
  /** The editing spline through the handles (paper eq. 3/4), thin, in the handles' colour. */
  private readonly handleSpline = new Ribbon(COLORS.handle, 0.55, 4);
  private handleSplineSamples = new Float64Array(0); // M×2, i = m*2
  private readonly compareCurve = new Ribbon(COLORS.ghost, 0.8, 3);
  private readonly deleted: Ribbon[] = [];
  private readonly inserted: Ribbon[] = [];
  private readonly originalPrints = new FootprintSet(COLORS.originalFootprint, 0.55);
  private readonly editedPrints = new FootprintSet(COLORS.editedFootprint, 0.75, LAYER_MAIN);
  /** The compare method's prints: drawn in the split view's right half only. */
  private readonly comparePrints = new FootprintSet(COLORS.ghost, 0.7, LAYER_COMPARE);
  private handles: THREE.InstancedMesh;
  private readonly handleMaterial = new THREE.MeshLambertMaterial({ color: 0xffffff });
  private readonly handleGeometry = new THREE.SphereGeometry(1, 20, 14);
  private readonly originalHandles: THREE.InstancedMesh;
  private handleCount = 0;
  private style: PathStyle = { groundY: 0, legLength: 1 };

  constructor() {
    this.handles = this.makeHandles(8);
    this.originalHandles = new THREE.InstancedMesh(
      new THREE.RingGeometry(0.8, 1, 24).rotateX(-Math.PI / 2),
      new THREE.MeshBasicMaterial({
        color: COLORS.handle,
        transparent: true,
        opacity: 0.6,
        side: THREE.DoubleSide,
      }),
      64,
    );
    this.originalHandles.count = 0;
    this.originalHandles.frustumCulled = false;
    // Split view: the edited path, target band and splice marks are the document's method's,
    // the compare ribbon the second method's; the rest is shared.
    for (const mesh of [this.editedPath.mesh, this.editedCurve.mesh]) mesh.layers.set(LAYER_MAIN);
    this.compareCurve.mesh.layers.set(LAYER_COMPARE);
    this.group.add(
      this.originalPath.mesh,
      this.editedCurve.mesh,
      this.handleSpline.mesh,
      this.editedPath.mesh,
      this.compareCurve.mesh,
      this.originalPrints.mesh,
      this.editedPrints.mesh,
      this.comparePrints.mesh,
      this.handles,
      this.originalHandles,
    );
  }

  private makeHandles(capacity: number): THREE.InstancedMesh {
    const mesh = new THREE.InstancedMesh(this.handleGeometry, this.handleMaterial, capacity);
    mesh.name = 'handles';
    mesh.frustumCulled = false;
    mesh.count = 0;
    mesh.renderOrder = 5;
    return mesh;
  }

  setStyle(style: PathStyle): void {
    this.style = style;
  }

  /** Radius of a handle sphere in clip units (also the picking radius). */
  get handleRadius(): number {
    return this.style.legLength * 0.16;
  }

  private get width(): number {
    return this.style.legLength * 0.05;
  }

  /** Least distance between drawn path points (see Ribbon): 4 % of a leg, ~3.5 cm. */
  private get spacing(): number {
    return this.style.legLength * 0.04;
  }

  setOriginalPath(points: ArrayLike<number>, count: number): void {
    this.originalPath.set(
      points,
      0,
      count,
      this.style.groundY + this.width * 0.1,
      this.width,
      this.spacing,
    );
  }

  setEditedPath(
    points: ArrayLike<number> | null,
    count: number,
    curve: ArrayLike<number> | null,
    curveCount: number,
  ): void {
    const y = this.style.groundY;
    if (points)
      this.editedPath.set(points, 0, count, y + this.width * 0.3, this.width * 0.8, this.spacing);
    else this.editedPath.set([], 0, 0, y, 0);
    if (curve)
      this.editedCurve.set(
        curve,
        0,
        curveCount,
        y + this.width * 0.2,
        this.width * 2.2,
        this.spacing,
      );
    else this.editedCurve.set([], 0, 0, y, 0);
  }

  /** Samples the Cardinal spline through the handles (what the drag reshapes). */
  private setHandleSpline(handles: ArrayLike<number> | null, n: number, tension: number): void {
    if (handles === null || n < 2) {
      this.handleSpline.set([], 0, 0, 0, 0);
      return;
    }
    const perSegment = 24;
    const M = (n - 1) * perSegment + 1;
    if (this.handleSplineSamples.length < M * 2) this.handleSplineSamples = new Float64Array(M * 2);
    const spline = new CardinalSpline(handles, tension);
    const out = this.handleSplineSamples;
    for (let m = 0; m < M; m++) {
      spline.evaluate(_splinePoint, m / perSegment);
      out[m * 2] = _splinePoint[0];
      out[m * 2 + 1] = _splinePoint[1];
    }
    this.handleSpline.set(out, 0, M, this.style.groundY + this.width * 0.25, this.width * 0.35);
  }

  setComparePath(points: ArrayLike<number> | null, count: number): void {
    if (points)
      this.compareCurve.set(
        points,
        0,
        count,
        this.style.groundY + this.width * 0.35,
        this.width * 0.6,
        this.spacing,
      );
    else this.compareCurve.set([], 0, 0, 0, 0);
  }

  /**
   * Marks runs of frames on a path: deleted runs on the original path, inserted runs on the
   * edited path. ranges: [start, end) pairs of frames into the given points.
   */
  setSplices(
    originalPoints: ArrayLike<number>,
    deletedRanges: readonly (readonly [number, number])[],
    editedPoints: ArrayLike<number> | null,
    insertedRanges: readonly (readonly [number, number])[],
  ): void {
    const y = this.style.groundY + this.width * 0.5;
    this.fill(this.deleted, COLORS.deleted, originalPoints, deletedRanges, y);
    this.fill(
      this.inserted,
      COLORS.inserted,
      editedPoints ?? [],
      editedPoints ? insertedRanges : [],
      y,
    );
  }

  private fill(
    pool: Ribbon[],
    color: number,
    points: ArrayLike<number>,
    ranges: readonly (readonly [number, number])[],
    y: number,
  ): void {
    while (pool.length < ranges.length) {
      const ribbon = new Ribbon(color, 1, 4);
      ribbon.mesh.layers.set(LAYER_MAIN);
      pool.push(ribbon);
      this.group.add(ribbon.mesh);
    }
    const count = points.length / 2;
    for (let k = 0; k < pool.length; k++) {
      if (k < ranges.length) {
        const start = Math.max(0, Math.min(count, ranges[k][0]));
        const end = Math.max(start, Math.min(count, ranges[k][1] + 1));
        pool[k].set(points, start, end, y, this.width * 2.6, this.spacing);
      } else pool[k].set([], 0, 0, y, 0);
    }
  }

  setFootprints(
    original: readonly FootprintPlacement[],
    edited: readonly FootprintPlacement[],
  ): void {
    const w = this.style.legLength * 0.09;
    const t = this.style.legLength * 0.01;
    const y = this.style.groundY + t;
    this.originalPrints.set(this.group, original, y, w, t);
    this.editedPrints.set(this.group, edited, y + t, w * 0.8, t);
  }

  /** The compare method's footprints; `visible` false hides them (the ghost view). */
  setComparePrints(prints: readonly FootprintPlacement[], visible: boolean): void {
    const w = this.style.legLength * 0.09;
    const t = this.style.legLength * 0.01;
    this.comparePrints.set(this.group, prints, this.style.groundY + 2 * t, w * 0.8, t);
    this.comparePrints.mesh.visible = visible;
  }

  /**
   * handles: N×2 (x, z), i = k*2; hover / dragged: handle index or -1.
   * original: N×2 positions before the edit (drawn as rings), or null.
   */
  setHandles(
    handles: ArrayLike<number> | null,
    original: ArrayLike<number> | null,
    hover: number,
    dragged: number,
    tension = 0,
  ): void {
    const n = handles ? handles.length / 2 : 0;
    this.setHandleSpline(handles, n, tension);
    if (n > this.handles.instanceMatrix.count) {
      this.group.remove(this.handles);
      this.handles.dispose();
      this.handles = this.makeHandles(n * 2);
      this.group.add(this.handles);
    }
    const r = this.handleRadius;
    const y = this.style.groundY + r;
    for (let k = 0; k < n; k++) {
      _position.set(handles![k * 2], y, handles![k * 2 + 1]);
      _scale.set(r, r, r);
      _matrix.compose(_position, _quat.identity(), _scale);
      this.handles.setMatrixAt(k, _matrix);
      const hex =
        k === dragged ? COLORS.handleDrag : k === hover ? COLORS.handleHover : COLORS.handle;
      this.handles.setColorAt(k, _color.setHex(hex));
    }
    this.handles.count = n;
    this.handles.instanceMatrix.needsUpdate = true;
    if (this.handles.instanceColor) this.handles.instanceColor.needsUpdate = true;
    this.handleCount = n;

    const m = original
      ? Math.min(original.length / 2, this.originalHandles.instanceMatrix.count)
      : 0;
    for (let k = 0; k < m; k++) {
      _position.set(original![k * 2], this.style.groundY + r * 0.05, original![k * 2 + 1]);
      _scale.set(r * 1.1, 1, r * 1.1);
      _matrix.compose(_position, _quat.identity(), _scale);
      this.originalHandles.setMatrixAt(k, _matrix);
    }
    this.originalHandles.count = m;
    this.originalHandles.instanceMatrix.needsUpdate = true;
  }

  /** World centre of handle k (for picking and projection); false when there is none. */
  handleCenter(out: THREE.Vector3, k: number): boolean {
    if (k < 0 || k >= this.handleCount) return false;
    this.handles.getMatrixAt(k, _matrix);
    out.setFromMatrixPosition(_matrix);
    return true;
  }

  get handleTotal(): number {
    return this.handleCount;
  }
}
