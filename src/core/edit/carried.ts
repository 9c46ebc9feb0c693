/**
 * The source path carried through the edit (design §2.1): the edit's turn of each source
 * frame's reference (edited minus original tangent, bridged over cusps), the turned heading,
 * and the carried fine path every source frame's root would take with nothing spliced.
 */
import { bridgeCusps, holdOverStands, type EditBase } from './base';
import { pointAtFraction, type EditCurve } from './curve';
import { angleDiff } from './placement';

const _cs = new Float64Array(2); // cos, sin of a heading
const _ref = new Float64Array(3);

/** F×2, i = f*2: cos, sin of the edited tangent heading at each source frame's place. */
let _carriedCS = new Float64Array(0);

export function carriedHeadingScratch(F: number): Float64Array {
  if (_carriedCS.length < F * 2) _carriedCS = new Float64Array(F * 2);
  return _carriedCS;
}

/** A heading within this of the edited tangent's line takes the tangent's exact value (rad). */
export const TANGENT_SNAP = 0.05;

let _editTurn = new Float64Array(0); // F: the edit's turn of each frame's reference
let _editTangent = new Float64Array(0); // F: the edited spline's tangent heading
let _editCS = new Float64Array(0); // F×2: its cos, sin
let _editPoint = new Float64Array(0); // F×2: the edited reference point (x, z)
let _editBridged = new Uint8Array(0); // F: 1 where the turn is bridged
// base.slideHeading (how far a frame sliding along the original path turns with it) and its
// bridged flags, held over the stands the last edit left standing (standsKept): base's own
// arrays where it left none.
let _slide: Float64Array = new Float64Array(0);
let _slideBridged: Uint8Array = new Uint8Array(0);
let _standsKept: Int32Array = new Int32Array(0); // the last edit's standsKept

/**
 * The last editTurns' turns (F) and bridged flags (F), and the heading a frame sliding along
 * the original path turns with and its flags, both held over the stands the edit leaves
 * standing: module scratch, never kept.
 */
export function lastEditTurns(): {
  readonly turn: Float64Array;
  readonly bridged: Uint8Array;
  readonly slide: Float64Array;
  readonly slideBridged: Uint8Array;
  /** [start, end) pairs: the stands the edit leaves standing (standsKept). */
  readonly standsKept: Int32Array;
} {
  return {
    turn: _editTurn,
    bridged: _editBridged,
    slide: _slide,
    slideBridged: _slideBridged,
    standsKept: _standsKept,
  };
}

/**
 * The edit's turn of each source frame's reference, F (into module scratch): the edited
 * spline's tangent heading minus the original's at the frame's own arc-length fraction. Past
 * a cusp a tangent flips by π (a handle where the path doubles back), and the two splines'
 * cusps rarely fall on the same frame: the turn is bridged over the frames around any frame
 * where either tangent flips (base.bridgeCusps), so the body turns smoothly there instead of
 * spinning round for the frames between.
 */
function editTurns(base: EditBase, edited: EditCurve): Float64Array {
  const F = base.frames;
  if (_editTurn.length < F) {
    _editTurn = new Float64Array(F);
    _editTangent = new Float64Array(F);
    _editCS = new Float64Array(F * 2);
    _editPoint = new Float64Array(F * 2);
    _editBridged = new Uint8Array(F);
  }
  const turn = _editTurn,
    tangent = _editTangent;
  const { segOf, phi } = base;
  const source = base.tangent;
  for (let f = 0; f < F; f++) {
    pointAtFraction(_ref, 0, edited, segOf[f], phi[f], _editCS, f * 2);
    _editPoint[f * 2] = _ref[0];
    _editPoint[f * 2 + 1] = _ref[1];
    tangent[f] = _ref[2];
    turn[f] = angleDiff(_ref[2], source[f]);
  }
  bridgeCusps(turn.subarray(0, F), tangent.subarray(0, F), source, base.blendHalf, _editBridged);
  // In a stand the body keeps the turn it walked in with, whatever the splines do there, and
  // a frame landing elsewhere in it does not turn with the original spline either.
  const kept = standsKept(base);
  _standsKept = kept;
  holdOverStands(turn.subarray(0, F), kept, _editBridged);
  if (kept.length === 0) {
    _slide = base.slideHeading;
    _slideBridged = base.slideBridged;
  } else {
    _slide = Float64Array.from(base.slideHeading);
    _slideBridged = Uint8Array.from(base.slideBridged);
    holdOverStands(_slide, kept, _slideBridged);
  }
  return turn;
}

/**
 * The stands (base.stands) whose edited spline is about as long as the original's over their
 * frames: those the edit leaves standing, where the turn is held. A stand the edit stretches
 * (a handle inside it pulled 60 cm aside) must travel, and its heading follows the tangent.
 */
function standsKept(base: EditBase): Int32Array {
  const st = base.stands;
  if (st.length === 0) return st;
  const kept: number[] = [];
  const slack = STAND_STRETCH_SLACK * base.analysis.legLength;
  const { ref } = base;
  for (let r = 0; r < st.length; r += 2) {
    let before = 0,
      after = 0;
    for (let f = st[r] + 1; f < st[r + 1]; f++) {
      before += Math.hypot(ref[f * 3] - ref[f * 3 - 3], ref[f * 3 + 1] - ref[f * 3 - 2]);
      after += Math.hypot(
        _editPoint[f * 2] - _editPoint[f * 2 - 2],
        _editPoint[f * 2 + 1] - _editPoint[f * 2 - 1],
      );
    }
    if (after - before < slack) kept.push(st[r], st[r + 1]);
  }
  return kept.length === st.length ? st : Int32Array.from(kept);
}

/** How much longer (leg lengths) the edited spline over a stand may be for it to stay a stand. */
const STAND_STRETCH_SLACK = 0.25;

/**
 * The heading of the edited reference where a frame's source reference heading `h` (the
 * original's, past cusps turned on) is turned by `turn`: the edited tangent's own `tangent`
 * (or it turned by π) when within TANGENT_SNAP of that, else the turned heading. Its cos, sin
 * into out[o], out[o + 1] (the tangent's `c`, `s` where that is taken).
 */
export function turnedHeading(
  h: number,
  turn: number,
  tangent: number,
  c: number,
  s: number,
  out: Float64Array,
  o: number,
  snap = TANGENT_SNAP,
): number {
  const target = h + turn;
  if (turn === 0 && target === tangent) {
    out[o] = c;
    out[o + 1] = s;
    return tangent;
  }
  if (turn !== 0) {
    const k = Math.round(angleDiff(target, tangent) / Math.PI);
    const snapped = k === 0 ? tangent : tangent + k * Math.PI;
    if (Math.abs(angleDiff(target, snapped)) < snap) {
      out[o] = k === 0 ? c : -c;
      out[o + 1] = k === 0 ? s : -s;
      return snapped;
    }
  }
  // Turned off the tangent's line (a bridged cusp), or nothing turned past a cusp of the
  // original: the turned heading itself (the source's exactly when nothing turned).
  out[o] = Math.cos(target);
  out[o + 1] = Math.sin(target);
  return target;
}

/**
 * The edited curve the animator sees (design §5 path fidelity): the source root's fine path
 * carried through the edit — every source frame's root placed by the path transform at its
 * own arc-length fraction on the edited spline, turned by `editTurns`, nothing deleted or
 * inserted — F×2, i = f*2. With no handle moved it is the source fine path.
 */
export function carriedFinePath(
  base: EditBase,
  edited: EditCurve,
  headingCS: Float64Array | null = null,
): Float64Array {
  const F = base.frames;
  const out = new Float64Array(F * 2); // F×2, i = f*2
  const { rel, ref } = base;
  const turn = editTurns(base, edited);
  for (let f = 0; f < F; f++) {
    turnedHeading(
      ref[f * 3 + 2],
      turn[f],
      _editTangent[f],
      _editCS[f * 2],
      _editCS[f * 2 + 1],
      _cs,
      0,
    );
    const c = _cs[0],
      s = _cs[1];
    if (headingCS !== null) {
      headingCS[f * 2] = c;
      headingCS[f * 2 + 1] = s;
    }
    const lat = rel[f * 3],
      along = rel[f * 3 + 2];
    out[f * 2] = _editPoint[f * 2] + lat * c + along * s;
    out[f * 2 + 1] = _editPoint[f * 2 + 1] - lat * s + along * c;
  }
  return out;
}
