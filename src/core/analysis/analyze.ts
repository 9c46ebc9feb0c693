/**
 * The analysis of a clip (paper §3.1–3.2, eq. 7; design §1–2): everything the edit step needs,
 * computed once per clip and parameter set.
 *
 * Pose conversion once; motion root; feet and units; world positions of only what is needed
 * (the root, hips, ankles and toes — FK over their ancestor chains, not the whole body);
 * contacts, events, cycles, λ and the path. Never throws for a clip without feet, without
 * travel or without cycles: those come back as null / empty with a warning.
 */
import { cycleStepLength, findCycles } from '../gait/cycles';
import { detectContacts } from '../gait/contacts';
import { contactEvents } from '../gait/events';
import {
  DEFAULT_ANALYSIS_PARAMS,
  type AnalysisParams,
  type Contacts,
  type Cycle,
  type Feet,
  type FootJoints,
  type GaitEvent,
} from '../gait/types';
import { headingOf } from '../math/angle';
import { angleBetween } from '../math/quat';
import { nodePositions } from '../motion/fk';
import { poseFromMotion } from '../motion/pose';
import { estimateUnits, findFeet, findMotionRoot, type FeetOverride } from '../motion/skeleton';
import type { Motion, NodeRef, Pose } from '../motion/types';
import { buildPathDetail } from '../path/path';
import type { Analysis } from './types';

/** A frame-0 pose jump larger than this (radians, on some joint) can be a T-pose frame. */
const TPOSE_JUMP = (45 * Math.PI) / 180;
/** ... when it is also this many times the clip's typical largest per-frame change. */
const TPOSE_RATIO = 10;
/** Root speed below which the travel direction is undefined, leg lengths per second. */
const MIN_TRAVEL_SPEED = 0.25;
/** λ below this fraction of the leg length means the clip does not travel. */
const MIN_LAMBDA = 0.2;
/** A root that never gets further than this (leg lengths) from its start does not travel. */
const MIN_EXTENT = 0.5;

export interface AnalysisOverrides {
  /** Foot joints (indices) or names to look for instead of the naming conventions. */
  readonly feet?: Feet | FeetOverride;
  /** Joint index of the motion root instead of the detected one. */
  readonly motionRoot?: number;
}

function isFeet(feet: Feet | FeetOverride): feet is Feet {
  return typeof (feet as Feet).left?.ankle === 'number';
}

/**
 * Analyses a clip: contacts, events, cycles, λ and path (see the module comment).
 * @param motion not modified.
 */
export function analyzeMotion(
  motion: Motion,
  params: Partial<AnalysisParams> = {},
  overrides: AnalysisOverrides = {},
): Analysis {
  const p: AnalysisParams = { ...DEFAULT_ANALYSIS_PARAMS, ...params };
  const warnings: string[] = [];
  const { skeleton, frameCount: F, frameTime } = motion;
  const pose = poseFromMotion(motion);
  const J = skeleton.joints.length;

  let motionRoot = overrides.motionRoot ?? -1;
  if (!(Number.isInteger(motionRoot) && motionRoot >= 0 && motionRoot < J)) {
    if (overrides.motionRoot !== undefined) {
      warnings.push(`motion root ${overrides.motionRoot} is not a joint; detecting it instead`);
    }
    motionRoot = findMotionRoot(motion, pose);
  }

  let feet: Feet | null;
  if (overrides.feet && isFeet(overrides.feet)) feet = overrides.feet;
  else {
    const found = findFeet(skeleton, overrides.feet, motion);
    feet = found.feet;
    if (found.feet === null) warnings.push(found.reason);
  }
  const units = estimateUnits(skeleton, feet);
  const legLength = units.legLength;
  const firstFrame = tposeFrames(pose);
  if (firstFrame > 0)
    warnings.push('frame 0 is a T-pose, not motion: ignored for contacts and path');

  // World positions of what the analysis needs: root, and per foot ankle, toe, hip.
  const nodes: NodeRef[] = [{ kind: 'joint', index: motionRoot }];
  if (feet) {
    for (const foot of [feet.left, feet.right]) {
      nodes.push({ kind: 'joint', index: foot.ankle }, toeNode(foot), {
        kind: 'joint',
        index: foot.hip,
      });
    }
  }
  const N = nodes.length;
  const world = F > 0 ? nodePositions(skeleton, pose, nodes, 0, F) : new Float64Array(0); // F×N×3

  const rootXZ = new Float64Array(F * 2); // F×2, i = f*2
  for (let f = 0; f < F; f++) {
    rootXZ[f * 2] = world[f * N * 3];
    rootXZ[f * 2 + 1] = world[f * N * 3 + 2];
  }
  const footPositions = new Float64Array(feet ? F * 4 * 3 : 0); // F×4×3, i = (f*4 + k)*3
  let facing: Float64Array | undefined;
  if (feet) {
    facing = new Float64Array(F);
    for (let f = 0; f < F; f++) {
      const base = f * N * 3;
      for (let c = 0; c < 3; c++) {
        footPositions[f * 12 + c] = world[base + 3 + c]; // left ankle
        footPositions[f * 12 + 3 + c] = world[base + 6 + c]; // left toe
        footPositions[f * 12 + 6 + c] = world[base + 12 + c]; // right ankle
        footPositions[f * 12 + 9 + c] = world[base + 15 + c]; // right toe
      }
      // facing: up × (right hip − left hip), as a heading (sin h, cos h) = (x, z)
      const vx = world[base + 18] - world[base + 9];
      const vz = world[base + 20] - world[base + 11];
      facing[f] = headingOf(vz, -vx); // 0, not atan2(0, −0) = π, if the hips coincide
    }
  }

  if (!Number.isInteger(p.controls) || p.controls < 2) {
    warnings.push(`${p.controls} control points is too few; using 4`);
  }
  const controls = !Number.isInteger(p.controls) || p.controls < 2 ? 4 : p.controls;
  if (controls > F && F > 0)
    warnings.push(`${controls} control points need ${controls} frames; using ${F}`);
  const { path } = buildPathDetail(
    rootXZ,
    F,
    frameTime,
    { controls, tension: p.tension },
    { facing, minSpeed: MIN_TRAVEL_SPEED * legLength, firstFrame },
  );

  let contacts: Contacts | null = null;
  let events: GaitEvent[] = [];
  let cycles: Cycle[] = [];
  let lambda: number | null = p.lambda !== null && p.lambda > 0 ? p.lambda : null;
  let inPlace = false;
  if (feet) {
    contacts = detectContacts(footPositions, F, frameTime, legLength, p, { firstFrame });
    events = contactEvents(contacts, F, firstFrame);
    cycles = findCycles(events, path.points, path.heading, frameTime, p);
    const step = cycleStepLength(cycles, p, MIN_LAMBDA * legLength);
    lambda = step.lambda;
    inPlace = step.inPlace === true;
    warnings.push(...step.warnings);
  }
  if (travelExtent(path.points, F, firstFrame) < MIN_EXTENT * legLength) {
    inPlace = true;
    if (!warnings.some((w) => w.startsWith('no travel'))) {
      warnings.push(
        `no travel: the root stays within ${(travelExtent(path.points, F, firstFrame) * units.cmPerUnit).toFixed(0)} cm ` +
          'of where it starts (in-place motion), so the path cannot be edited',
      );
    }
  } else if (feet && cycles.length === 0) {
    warnings.push('no motion cycle found (no left lift → left land → right lift → right land)');
  }

  return {
    motion,
    params: { ...p, controls: Math.min(controls, Math.max(F, 1)) },
    pose,
    motionRoot,
    feet,
    legLength,
    cmPerUnit: units.cmPerUnit,
    footPositions,
    contacts,
    events,
    cycles,
    lambda,
    path,
    warnings,
    firstFrame,
    inPlace,
  };
}

function toeNode(foot: FootJoints): NodeRef {
  if (foot.toe >= 0) return { kind: 'joint', index: foot.toe };
  if (foot.toeEnd >= 0) return { kind: 'end', index: foot.toeEnd };
  return { kind: 'joint', index: foot.ankle };
}

/** Largest (x, z) distance of the path from its first motion frame. */
function travelExtent(points: Float64Array, F: number, first: number): number {
  let extent = 0;
  for (let f = first; f < F; f++) {
    extent = Math.max(
      extent,
      Math.hypot(points[f * 2] - points[first * 2], points[f * 2 + 1] - points[first * 2 + 1]),
    );
  }
  return extent;
}

/**
 * 1 when frame 0 is a synthetic T-pose (cgspeed's conversions add one): some joint turns by
 * more than TPOSE_JUMP between frames 0 and 1, and by more than TPOSE_RATIO times the clip's
 * typical largest per-frame turn (median over the next frames). Else 0.
 */
export function tposeFrames(pose: Pose): number {
  const { frameCount: F, jointCount: J, lrot } = pose;
  if (F < 3) return 0;
  const maxTurn = (f: number): number => {
    let m = 0;
    for (let j = 0; j < J; j++)
      m = Math.max(m, angleBetween(lrot, (f * J + j) * 4, lrot, ((f + 1) * J + j) * 4));
    return m;
  };
  const jump = maxTurn(0);
  if (jump <= TPOSE_JUMP) return 0;
  const samples: number[] = [];
  for (let f = 1; f + 1 < F && samples.length < 60; f++) samples.push(maxTurn(f));
  samples.sort((a, b) => a - b);
  const typical = samples[Math.floor(samples.length / 2)];
  return jump > TPOSE_RATIO * typical ? 1 : 0;
}
