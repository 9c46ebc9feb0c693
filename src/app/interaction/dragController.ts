/**
 * Handle dragging, written against injected functions so it runs in node tests with
 * synthetic pointer events (tldraw `DraggingHandle`: mark on down, recompute from the start
 * state on every move, commit once on up, Escape restores the mark).
 *
 * The handle keeps its grab offset: on pointer down we remember where the ground was hit
 * and where the handle stood; each move sends the ABSOLUTE position start + (hit − startHit)
 * rather than summing deltas, so coalesced or dropped moves cannot drift.
 */

/** The parts of a PointerEvent the controller reads. x, y: CSS px relative to the canvas. */
export interface PointerInput {
  readonly pointerId: number;
  readonly x: number;
  readonly y: number;
  /** 0 = primary (left) button; ignored on move. */
  readonly button: number;
  readonly timeStamp: number;
}

export interface GroundPoint {
  x: number;
  z: number;
}

export interface DragHost {
  /** Index of the handle under (x, y), or -1. */
  pickHandle(x: number, y: number): number;
  /** Writes the ground-plane point under (x, y) into out; false when the ray misses it. */
  groundAt(out: GroundPoint, x: number, y: number): boolean;
  /** Writes handle index's current position into out; false when there is no such handle. */
  handlePosition(out: GroundPoint, index: number): boolean;
  setHover(index: number | null): void;
  beginDrag(index: number): void;
  /** Absolute ground position of the dragged handle. */
  dragTo(x: number, z: number): void;
  endDrag(): void;
  cancelDrag(): void;
  /** Orbit/pan/zoom must not see the pointer while a handle is dragged. */
  setOrbitEnabled(enabled: boolean): void;
  capturePointer(pointerId: number): void;
  releasePointer(pointerId: number): void;
  /** Optional: a move was applied (the benchmark measures move → rendered frame). */
  moved?(timeStamp: number): void;
}

export type DragPhase = 'idle' | 'dragging';

export class DragController {
  private readonly host: DragHost;
  private phase: DragPhase = 'idle';
  private index = -1;
  private pointerId = -1;
  private hover = -1;
  private readonly startHit: GroundPoint = { x: 0, z: 0 };
  private readonly startHandle: GroundPoint = { x: 0, z: 0 };
  private readonly hit: GroundPoint = { x: 0, z: 0 };
  /** Pointers held down on empty space (orbiting): no hover picking meanwhile. */
  private orbitPointers = 0;

  constructor(host: DragHost) {
    this.host = host;
  }

  get state(): { readonly phase: DragPhase; readonly index: number; readonly hover: number } {
    return { phase: this.phase, index: this.index, hover: this.hover };
  }

  /** Returns true when the event started a handle drag (the caller keeps it from the orbit). */
  pointerDown(e: PointerInput): boolean {
    if (this.phase === 'dragging') return true;
    if (e.button !== 0) {
      this.orbitPointers++;
      return false;
    }
    const index = this.host.pickHandle(e.x, e.y);
    if (
      index < 0 ||
      !this.host.groundAt(this.startHit, e.x, e.y) ||
      !this.host.handlePosition(this.startHandle, index)
    ) {
      this.orbitPointers++;
      return false;
    }
    this.phase = 'dragging';
    this.index = index;
    this.pointerId = e.pointerId;
    this.host.setOrbitEnabled(false);
    this.host.capturePointer(e.pointerId);
    this.setHover(index);
    this.host.beginDrag(index);
    return true;
  }

  pointerMove(e: PointerInput): void {
    if (this.phase === 'dragging') {
      if (e.pointerId !== this.pointerId) return;
      if (!this.host.groundAt(this.hit, e.x, e.y)) return;
      this.host.dragTo(
        this.startHandle.x + (this.hit.x - this.startHit.x),
        this.startHandle.z + (this.hit.z - this.startHit.z),
      );
      this.host.moved?.(e.timeStamp);
      return;
    }
    if (this.orbitPointers > 0) return;
    this.setHover(this.host.pickHandle(e.x, e.y));
  }

  pointerUp(e: PointerInput): void {
    if (this.phase !== 'dragging') {
      this.orbitPointers = Math.max(0, this.orbitPointers - 1);
      return;
    }
    if (e.pointerId !== this.pointerId) return;
    this.finish();
    this.host.endDrag();
    this.setHover(this.host.pickHandle(e.x, e.y));
  }

  /** pointercancel / lostpointercapture: the browser took the pointer away; keep the move. */
  pointerCancel(e: PointerInput): void {
    if (this.phase !== 'dragging') {
      this.orbitPointers = Math.max(0, this.orbitPointers - 1);
      return;
    }
    if (e.pointerId !== this.pointerId) return;
    this.finish();
    this.host.endDrag();
  }

  /** Returns true when the key was used (Escape during a drag). */
  keyDown(key: string): boolean {
    if (key !== 'Escape' || this.phase !== 'dragging') return false;
    this.finish();
    this.host.cancelDrag();
    return true;
  }

  /** Pointer left the canvas: no hover. */
  pointerLeave(): void {
    if (this.phase === 'idle') this.setHover(-1);
  }

  private finish(): void {
    const id = this.pointerId;
    this.phase = 'idle';
    this.index = -1;
    this.pointerId = -1;
    this.host.releasePointer(id);
    this.host.setOrbitEnabled(true);
  }

  private setHover(index: number): void {
    if (index === this.hover) return;
    this.hover = index;
    this.host.setHover(index < 0 ? null : index);
  }
}
