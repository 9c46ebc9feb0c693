import { describe, expect, it } from 'vitest';
import {
  DragController,
  type DragHost,
  type GroundPoint,
  type PointerInput,
} from '../../../../src/app/interaction/dragController';

/**
 * A fake scene: handles are discs of radius 10 px in screen space; the ground point under a
 * pixel is (x / 10, y / 10) (an orthographic top view at 10 px per unit).
 */
function makeHost(handles: [number, number][]) {
  const log: string[] = [];
  const positions = handles.map(([x, z]) => ({ x, z }));
  const calls = {
    dragTo: [] as [number, number][],
    orbit: [] as boolean[],
    captured: new Set<number>(),
  };
  const host: DragHost = {
    pickHandle(x, y) {
      return positions.findIndex((p) => Math.hypot(p.x * 10 - x, p.z * 10 - y) <= 10);
    },
    groundAt(out: GroundPoint, x, y) {
      if (x < 0) return false; // a ray that misses the ground
      out.x = x / 10;
      out.z = y / 10;
      return true;
    },
    handlePosition(out, index) {
      const p = positions[index];
      if (!p) return false;
      out.x = p.x;
      out.z = p.z;
      return true;
    },
    setHover: (index) => log.push(`hover ${index}`),
    beginDrag: (index) => log.push(`begin ${index}`),
    dragTo: (x, z) => {
      calls.dragTo.push([x, z]);
      log.push('dragTo');
    },
    endDrag: () => log.push('end'),
    cancelDrag: () => log.push('cancel'),
    setOrbitEnabled: (on) => calls.orbit.push(on),
    capturePointer: (id) => calls.captured.add(id),
    releasePointer: (id) => calls.captured.delete(id),
  };
  return { host, log, calls };
}

const ptr = (x: number, y: number, extra: Partial<PointerInput> = {}): PointerInput => ({
  pointerId: 1,
  x,
  y,
  button: 0,
  timeStamp: 0,
  ...extra,
});

describe('DragController', () => {
  it('drags a handle with its grab offset kept and commits once', () => {
    const { host, log, calls } = makeHost([
      [5, 5],
      [20, 5],
    ]);
    const drag = new DragController(host);
    // Grab handle 1 (centre 200, 50) 4 px to the right of its centre.
    expect(drag.pointerDown(ptr(204, 50))).toBe(true);
    expect(drag.state).toEqual({ phase: 'dragging', index: 1, hover: 1 });
    expect(calls.orbit).toEqual([false]);
    expect(calls.captured.has(1)).toBe(true);
    drag.pointerMove(ptr(214, 70));
    drag.pointerMove(ptr(254, 90));
    // Absolute positions from the start state: handle (20, 5) + (hit − startHit).
    expect(calls.dragTo[0][0]).toBeCloseTo(21, 12);
    expect(calls.dragTo[0][1]).toBeCloseTo(7, 12);
    expect(calls.dragTo[1][0]).toBeCloseTo(25, 12);
    expect(calls.dragTo[1][1]).toBeCloseTo(9, 12);
    drag.pointerUp(ptr(254, 90));
    expect(log.filter((l) => l === 'end')).toHaveLength(1);
    expect(log.filter((l) => l.startsWith('begin'))).toEqual(['begin 1']);
    expect(calls.orbit).toEqual([false, true]);
    expect(calls.captured.size).toBe(0);
    expect(drag.state.phase).toBe('idle');
  });

  it('leaves a press on empty space to the orbit controls and does not hover while orbiting', () => {
    const { host, log, calls } = makeHost([[5, 5]]);
    const drag = new DragController(host);
    expect(drag.pointerDown(ptr(500, 500))).toBe(false);
    drag.pointerMove(ptr(50, 50)); // passes over the handle while orbiting
    drag.pointerUp(ptr(50, 50));
    expect(log).toEqual([]);
    expect(calls.orbit).toEqual([]);
    expect(calls.dragTo).toEqual([]);
    // After the orbit ends, hovering works again.
    drag.pointerMove(ptr(51, 50));
    expect(log).toEqual(['hover 0']);
    drag.pointerLeave();
    expect(log).toEqual(['hover 0', 'hover null']);
  });

  it('Escape cancels the drag: cancel instead of end, orbit back on, later moves ignored', () => {
    const { host, log, calls } = makeHost([[5, 5]]);
    const drag = new DragController(host);
    drag.pointerDown(ptr(50, 50));
    drag.pointerMove(ptr(80, 80));
    expect(drag.keyDown('Escape')).toBe(true);
    drag.pointerMove(ptr(120, 120));
    drag.pointerUp(ptr(120, 120));
    expect(log).toContain('cancel');
    expect(log).not.toContain('end');
    expect(calls.dragTo).toHaveLength(1);
    expect(calls.orbit).toEqual([false, true]);
    expect(calls.captured.size).toBe(0);
    expect(drag.keyDown('Escape')).toBe(false);
  });

  it('ignores other pointers, secondary buttons and moves whose ray misses the ground', () => {
    const { host, log, calls } = makeHost([[5, 5]]);
    const drag = new DragController(host);
    expect(drag.pointerDown(ptr(50, 50, { button: 2 }))).toBe(false);
    drag.pointerUp(ptr(50, 50, { button: 2 }));
    expect(drag.pointerDown(ptr(50, 50))).toBe(true);
    drag.pointerMove(ptr(90, 90, { pointerId: 7 }));
    drag.pointerMove(ptr(-5, 90));
    drag.pointerUp(ptr(90, 90, { pointerId: 7 }));
    expect(calls.dragTo).toEqual([]);
    expect(drag.state.phase).toBe('dragging');
    drag.pointerCancel(ptr(0, 0));
    expect(drag.state.phase).toBe('idle');
    expect(log.filter((l) => l === 'end')).toHaveLength(1);
  });

  it('reports each applied move to the optional latency probe', () => {
    const { host } = makeHost([[5, 5]]);
    const stamps: number[] = [];
    host.moved = (t) => stamps.push(t);
    const drag = new DragController(host);
    drag.pointerDown(ptr(50, 50));
    drag.pointerMove(ptr(60, 50, { timeStamp: 12 }));
    drag.pointerMove(ptr(70, 50, { timeStamp: 20 }));
    drag.pointerUp(ptr(70, 50));
    expect(stamps).toEqual([12, 20]);
  });
});
