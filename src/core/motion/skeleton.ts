/**
 * Skeleton understanding (design §2.7–2.8): the motion root, the feet and the units.
 */
import type { Feet, FootJoints, Side } from '../gait/types';
import { jointChainPositions, worldPositions } from './fk';
import type { Motion, Pose, Skeleton } from './types';

/** Offsets shorter than this (relative to the skeleton's rest size) count as zero-length bones. */
const ZERO_LENGTH = 1e-6;

/** World positions of every joint with zero rotations (the rest pose from OFFSETs): J×3. */
export function restPositions(skeleton: Skeleton): Float64Array {
  const J = skeleton.joints.length;
  const out = new Float64Array(J * 3); // J×3, i = j*3
  for (let j = 0; j < J; j++) {
    const { parent, offset } = skeleton.joints[j];
    for (let a = 0; a < 3; a++)
      out[j * 3 + a] = (parent >= 0 ? out[parent * 3 + a] : 0) + offset[a];
  }
  return out;
}

/** Largest extent of the rest pose (joints and End Sites) along x, y or z, clip units. */
export function restSize(skeleton: Skeleton): number {
  const rest = restPositions(skeleton);
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  const add = (x: number, y: number, z: number) => {
    const v = [x, y, z];
    for (let a = 0; a < 3; a++) {
      lo[a] = Math.min(lo[a], v[a]);
      hi[a] = Math.max(hi[a], v[a]);
    }
  };
  for (let j = 0; j < skeleton.joints.length; j++)
    add(rest[j * 3], rest[j * 3 + 1], rest[j * 3 + 2]);
  for (const e of skeleton.endSites) {
    const p = e.parent * 3;
    add(rest[p] + e.offset[0], rest[p + 1] + e.offset[1], rest[p + 2] + e.offset[2]);
  }
  if (lo[0] === Infinity) return 0;
  return Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

/**
 * The motion root (design §2.8): the topmost joint whose world position moves over the clip.
 * Some exporters keep the BVH ROOT static and move a child (Bandai: `joint_Root` stays at the
 * origin, `Hips` walks). Going down from the ROOTs through joints that never move (by more
 * than 1e-4 × the skeleton's rest size), the first level with a moving joint gives the answer:
 * the moving joint with the most descendants (the body, not a prop or a tail), ties broken by
 * the larger horizontal travel. When nothing moves, joint 0.
 */
export function findMotionRoot(motion: Motion, pose: Pose): number {
  const { skeleton } = motion;
  const J = skeleton.joints.length;
  const F = pose.frameCount;
  if (J === 0 || F < 2) return 0;
  const eps = 1e-4 * Math.max(restSize(skeleton), 1e-12);
  const subtree = new Int32Array(J).fill(1);
  for (let j = J - 1; j > 0; j--) {
    const p = skeleton.joints[j].parent;
    if (p >= 0) subtree[p] += subtree[j];
  }
  let frontier: number[] = [];
  for (let j = 0; j < J; j++) if (skeleton.joints[j].parent < 0) frontier.push(j);
  while (frontier.length > 0) {
    const joints = Int32Array.from(frontier);
    const N = joints.length;
    const pos = jointChainPositions(skeleton, pose, joints, 0, F); // F×N×3, i = (f*N + n)*3
    let best = -1,
      bestSize = 0,
      bestTravel = 0;
    for (let n = 0; n < N; n++) {
      const x0 = pos[n * 3],
        y0 = pos[n * 3 + 1],
        z0 = pos[n * 3 + 2];
      let travel = 0,
        moved = 0;
      for (let f = 1; f < F; f++) {
        const o = (f * N + n) * 3;
        const dx = pos[o] - x0,
          dy = pos[o + 1] - y0,
          dz = pos[o + 2] - z0;
        travel = Math.max(travel, Math.hypot(dx, dz));
        moved = Math.max(moved, Math.hypot(dx, dy, dz));
      }
      if (moved <= eps) continue;
      const size = subtree[joints[n]];
      if (size > bestSize || (size === bestSize && travel > bestTravel)) {
        best = joints[n];
        bestSize = size;
        bestTravel = travel;
      }
    }
    if (best >= 0) return best;
    const next: number[] = [];
    for (let j = 0; j < J; j++) if (frontier.includes(skeleton.joints[j].parent)) next.push(j);
    frontier = next;
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Feet by name

export type NamePart = 'ankle' | 'toe' | 'knee' | 'hip' | 'hand' | 'head';

const PART_WORDS: Readonly<Record<string, NamePart>> = {
  foot: 'ankle',
  ankle: 'ankle',
  toe: 'toe',
  toes: 'toe',
  toebase: 'toe',
  ball: 'toe',
  leg: 'knee',
  knee: 'knee',
  lowerleg: 'knee',
  lowleg: 'knee',
  shin: 'knee',
  calf: 'knee',
  shank: 'knee',
  upleg: 'hip',
  upperleg: 'hip',
  hip: 'hip',
  thigh: 'hip',
  thighbend: 'hip',
  hand: 'hand',
  wrist: 'hand',
  head: 'head',
};

/**
 * Words of a joint name: namespace (`mixamorig7:`) dropped, split at separators and camelCase
 * and digit boundaries, lower case. `LHipJoint` → [l, hip, joint]; `Bip01_L_Toe0` →
 * [bip, 01, l, toe, 0]; `mixamorig:LeftToeBase` → [left, toe, base].
 */
export function nameWords(name: string): string[] {
  const bare = name.slice(Math.max(name.lastIndexOf(':'), name.lastIndexOf('|')) + 1);
  return bare
    .replace(/([a-z0-9])([A-Z])/g, '$1 $2')
    .replace(/([A-Z])([A-Z][a-z])/g, '$1 $2')
    .replace(/([A-Za-z])([0-9])/g, '$1 $2')
    .replace(/([0-9])([A-Za-z])/g, '$1 $2')
    .split(/[^A-Za-z0-9]+/)
    .filter((t) => t.length > 0)
    .map((t) => t.toLowerCase());
}

const SIDE_WORDS: Readonly<Record<string, Side>> = {
  l: 'left',
  left: 'left',
  r: 'right',
  right: 'right',
};

/**
 * Side and body part of a joint name, or null: a side word (`Left`, `L`, `l`, `Right`, `R`,
 * `r`) anywhere plus a part word made of the other non-numeric words (`Foot_L`, `LeftFoot`,
 * `lFoot`, `Bip01 L Foot`), or one word with a side prefix or suffix (`lhand`, `footl`).
 */
export function classifyName(name: string): { side: Side | null; part: NamePart } | null {
  const words = nameWords(name).filter((w) => !/^[0-9]+$/.test(w) && w !== 'bip');
  let side: Side | null = null;
  const rest: string[] = [];
  for (const w of words) {
    const s = SIDE_WORDS[w];
    if (s !== undefined && side === null) side = s;
    else rest.push(w);
  }
  const base = rest.join('');
  const part = PART_WORDS[base];
  if (part !== undefined) return { side, part };
  if (side === null) {
    for (const [word, s] of Object.entries(SIDE_WORDS)) {
      if (base.startsWith(word) && PART_WORDS[base.slice(word.length)] !== undefined) {
        return { side: s, part: PART_WORDS[base.slice(word.length)] };
      }
      if (base.endsWith(word) && PART_WORDS[base.slice(0, -word.length)] !== undefined) {
        return { side: s, part: PART_WORDS[base.slice(0, -word.length)] };
      }
    }
  }
  return null;
}

export interface FootOverride {
  /** Name of the ankle joint (exact, or equal after dropping namespace, case and separators). */
  readonly ankle: string;
  /** Name of the toe joint; null for none; omitted to detect it below the ankle. */
  readonly toe?: string | null;
}
export interface FeetOverride {
  readonly left?: FootOverride;
  readonly right?: FootOverride;
}

export type FeetResult =
  { readonly feet: Feet; readonly reason: null } | { readonly feet: null; readonly reason: string };

function normalizedName(name: string): string {
  return nameWords(name).join('');
}

function findByName(skeleton: Skeleton, name: string): number {
  const exact = skeleton.joints.findIndex((j) => j.name === name);
  if (exact >= 0) return exact;
  const n = normalizedName(name);
  return skeleton.joints.findIndex((j) => normalizedName(j.name) === n);
}

function offsetLength(skeleton: Skeleton, j: number): number {
  const o = skeleton.joints[j].offset;
  return Math.hypot(o[0], o[1], o[2]);
}

function isAncestor(skeleton: Skeleton, a: number, j: number): boolean {
  for (let p = skeleton.joints[j].parent; p >= 0; p = skeleton.joints[p].parent)
    if (p === a) return true;
  return false;
}

/**
 * The joint one real bone above j: skip j's own zero-length link to its parent, take the
 * parent, then climb while that joint sits on its parent (zero-length), so the result is the
 * first non-zero-length joint of the cluster (LeftUpLeg, not the zero-length LHipJoint above).
 */
function boneAbove(skeleton: Skeleton, j: number, zero: number): number {
  let c = j;
  while (skeleton.joints[c].parent >= 0 && offsetLength(skeleton, c) <= zero)
    c = skeleton.joints[c].parent;
  let p = skeleton.joints[c].parent;
  if (p < 0) return -1;
  while (skeleton.joints[p].parent >= 0 && offsetLength(skeleton, p) <= zero) {
    const up = skeleton.joints[p].parent;
    // stop below a joint that has other children (the pelvis): the leg starts here
    if (skeleton.joints.filter((k) => k.parent === up).length > 1) break;
    p = up;
  }
  return p;
}

/** The nearest descendant of j (breadth first) for which pick() holds, or -1. */
function nearestDescendant(skeleton: Skeleton, j: number, pick: (k: number) => boolean): number {
  let frontier = [j];
  while (frontier.length > 0) {
    const next: number[] = [];
    for (const f of frontier) {
      for (let k = f + 1; k < skeleton.joints.length; k++) {
        if (skeleton.joints[k].parent !== f) continue;
        if (pick(k)) return k;
        next.push(k);
      }
    }
    frontier = next;
  }
  return -1;
}

/** First End Site (file order) hanging from j or from a joint below j. */
function endSiteBelow(skeleton: Skeleton, j: number): number {
  const direct = skeleton.endSites.findIndex((e) => e.parent === j);
  if (direct >= 0) return direct;
  return skeleton.endSites.findIndex((e) => isAncestor(skeleton, j, e.parent));
}

function footChain(
  skeleton: Skeleton,
  ankle: number,
  toe: number,
  zero: number,
): FootJoints | string {
  const name = skeleton.joints[ankle].name;
  const knee = boneAbove(skeleton, ankle, zero);
  if (knee < 0) return `no knee above ${name}`;
  const hip = boneAbove(skeleton, knee, zero);
  if (hip < 0) return `no hip above ${skeleton.joints[knee].name}`;
  const toeEnd = endSiteBelow(skeleton, toe >= 0 ? toe : ankle);
  return { ankle, toe, toeEnd, hip, knee };
}

const LOOKED_FOR =
  'looked for names like LeftFoot/LeftAnkle/Foot_L/lFoot (and Right…), any namespace prefix';

/**
 * The left and right foot joints (design §2.7): ankle and toe by name — CMU MotionBuilder
 * (LeftFoot, LeftToeBase), CMU 3dsMax (LeftAnkle, LeftToe), Mixamo (`mixamorig7:LeftFoot`),
 * Daz (lFoot, lToe), Bandai (Foot_L, Toes_L), 3ds Max Biped (`Bip01 L Foot`, `Bip01 L Toe0`)
 * and generic left/right prefixes or suffixes; case, separators and namespaces ignored. The
 * knee and hip are found by walking up from the ankle skipping zero-length bones (so the hip is
 * LeftUpLeg, not the zero-length LHipJoint). `override` names the ankle (and toe) per side.
 *
 * With `motion` (and no override), the feet are also checked against its middle frame: a
 * standing human has an upright torso (hips → head) and hands well above the feet. A
 * quadruped such as the Truebones elephant (3ds Max Biped names on four legs) fails that and
 * gets "no feet found" instead of its hind legs.
 */
export function findFeet(skeleton: Skeleton, override?: FeetOverride, motion?: Motion): FeetResult {
  const J = skeleton.joints.length;
  if (J === 0) return { feet: null, reason: 'no feet found: the skeleton has no joints' };
  const zero = ZERO_LENGTH * Math.max(restSize(skeleton), 1e-12);
  const classes = skeleton.joints.map((j) => classifyName(j.name));
  const sides: Partial<Record<Side, FootJoints>> = {};
  for (const side of ['left', 'right'] as const) {
    const ov = override?.[side];
    let ankle: number;
    let toe = -1;
    if (ov !== undefined) {
      ankle = findByName(skeleton, ov.ankle);
      if (ankle < 0) return { feet: null, reason: `override: no joint named "${ov.ankle}"` };
      if (typeof ov.toe === 'string') {
        toe = findByName(skeleton, ov.toe);
        if (toe < 0) return { feet: null, reason: `override: no joint named "${ov.toe}"` };
        if (!isAncestor(skeleton, ankle, toe)) {
          return { feet: null, reason: `override: "${ov.toe}" is not below "${ov.ankle}"` };
        }
      } else if (ov.toe === undefined) {
        toe = nearestDescendant(skeleton, ankle, (k) => classes[k]?.part === 'toe');
      }
    } else {
      ankle = classes.findIndex((c) => c !== null && c.part === 'ankle' && c.side === side);
      if (ankle < 0)
        return { feet: null, reason: `no feet found: no ${side} ankle joint (${LOOKED_FOR})` };
      toe = nearestDescendant(
        skeleton,
        ankle,
        (k) => classes[k]?.part === 'toe' && (classes[k]?.side ?? side) === side,
      );
    }
    const chain = footChain(skeleton, ankle, toe, zero);
    if (typeof chain === 'string') return { feet: null, reason: `no feet found: ${chain}` };
    sides[side] = chain;
  }
  const left = sides.left as FootJoints;
  const right = sides.right as FootJoints;
  if (left.ankle === right.ankle || left.knee === right.knee || left.hip === right.hip) {
    return {
      feet: null,
      reason: `no feet found: left and right legs share joint(s) (${skeleton.joints[left.ankle].name})`,
    };
  }
  const feet: Feet = { left, right };
  if (motion !== undefined && override === undefined && motion.frameCount > 0) {
    const why = notStandingHuman(skeleton, feet, classes, motion);
    if (why !== null)
      return { feet: null, reason: `no feet found: ${why} — name the feet with an override` };
  }
  return { feet, reason: null };
}

/** Why frame ⌊F/2⌋ of the motion does not look like a standing human with these feet, or null. */
function notStandingHuman(
  skeleton: Skeleton,
  feet: Feet,
  classes: readonly ({ side: Side | null; part: NamePart } | null)[],
  motion: Motion,
): string | null {
  const f = Math.floor(motion.frameCount / 2);
  const pos = worldPositions(motion, f, f + 1); // 1×K×3, nodes in file order
  const nodeOf = new Int32Array(skeleton.joints.length);
  skeleton.order.forEach((n, k) => {
    if (n.kind === 'joint') nodeOf[n.index] = k;
  });
  const y = (j: number) => pos[nodeOf[j] * 3 + 1];
  const p3 = (j: number) => [pos[nodeOf[j] * 3], pos[nodeOf[j] * 3 + 1], pos[nodeOf[j] * 3 + 2]];
  const legLength = estimateUnits(skeleton, feet).legLength;
  let ground = Infinity;
  for (const foot of [feet.left, feet.right]) {
    ground = Math.min(ground, y(foot.ankle));
    if (foot.toe >= 0) ground = Math.min(ground, y(foot.toe));
  }
  const reasons: string[] = [];
  // Torso: from the joint where the legs meet up to the head.
  let pelvis = feet.left.hip;
  while (pelvis >= 0 && !isAncestor(skeleton, pelvis, feet.right.hip))
    pelvis = skeleton.joints[pelvis].parent;
  const head = classes.findIndex((c) => c !== null && c.part === 'head' && c.side === null);
  if (pelvis >= 0 && head >= 0 && !isAncestor(skeleton, head, pelvis)) {
    const a = p3(pelvis),
      b = p3(head);
    const d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    if (d[1] < 0.5 * Math.hypot(d[0], d[1], d[2])) {
      reasons.push(
        `in frame ${f} the torso ${skeleton.joints[pelvis].name} → ${skeleton.joints[head].name} is not upright`,
      );
    }
  }
  const legJoints = [feet.left.hip, feet.right.hip];
  for (let j = 0; j < skeleton.joints.length; j++) {
    if (classes[j]?.part !== 'hand') continue;
    if (legJoints.some((h) => h === j || isAncestor(skeleton, h, j))) continue;
    if (y(j) - ground < 0.25 * legLength) {
      reasons.push(`${skeleton.joints[j].name} is as low as the feet (four legs?)`);
      break;
    }
  }
  return reasons.length > 0
    ? `the skeleton does not stand like a human: ${reasons.join('; ')}`
    : null;
}

// ---------------------------------------------------------------------------------------------
// Units

/** Hip joint height above the ground of an adult, cm (Drillis & Contini: 0.53 × 170 cm stature). */
export const HIP_HEIGHT_CM = 90;
/** Stature assumed when there are no feet, cm. */
export const STATURE_CM = 170;
/** Ankle height / (thigh + shank length): 0.039 / 0.491 of stature (Drillis & Contini). */
export const ANKLE_HEIGHT_RATIO = 0.039 / 0.491;
/** Hip height / stature (Drillis & Contini). */
const HIP_OF_STATURE = 0.53;

export interface UnitsEstimate {
  /** Hip to ground (thigh + shank + ankle height), clip units. */
  readonly legLength: number;
  /** Centimetres per clip unit. */
  readonly cmPerUnit: number;
  /** What the estimate rests on. */
  readonly source: 'legs' | 'height';
}

/** Distance hip→knee + knee→ankle in the rest pose (OFFSETs, rotation-free), mean of both legs. */
function thighPlusShank(skeleton: Skeleton, feet: Feet): number {
  const rest = restPositions(skeleton);
  const d = (a: number, b: number) =>
    Math.hypot(
      rest[a * 3] - rest[b * 3],
      rest[a * 3 + 1] - rest[b * 3 + 1],
      rest[a * 3 + 2] - rest[b * 3 + 2],
    );
  const leg = (f: FootJoints) => d(f.hip, f.knee) + d(f.knee, f.ankle);
  return 0.5 * (leg(feet.left) + leg(feet.right));
}

/**
 * Units from leg length (design §3): legLength = (hip→knee + knee→ankle) from the OFFSET
 * chain × (1 + ANKLE_HEIGHT_RATIO); a human hip is HIP_HEIGHT_CM = 90 cm above the ground, so
 * cmPerUnit = 90 / legLength (CMU ≈ 5.7, Bandai/Mixamo ≈ 1). Without feet: the rest pose's
 * largest extent is taken as a STATURE_CM = 170 cm person and legLength = 0.53 × that. The
 * ankle height is a ratio because bone-aligned rigs (Bandai) have no usable vertical in their
 * rest pose. Never NaN: a degenerate skeleton gives cmPerUnit 1.
 */
export function estimateUnits(skeleton: Skeleton, feet: Feet | null): UnitsEstimate {
  if (feet !== null) {
    const legs = thighPlusShank(skeleton, feet);
    if (legs > 0) {
      const legLength = legs * (1 + ANKLE_HEIGHT_RATIO);
      return { legLength, cmPerUnit: HIP_HEIGHT_CM / legLength, source: 'legs' };
    }
  }
  const size = restSize(skeleton);
  if (!(size > 0)) return { legLength: 1, cmPerUnit: 1, source: 'height' };
  return { legLength: HIP_OF_STATURE * size, cmPerUnit: STATURE_CM / size, source: 'height' };
}
