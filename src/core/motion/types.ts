/**
 * Skeleton, Motion and Pose: the data every core module shares.
 *
 * Glossary (fairmotion style): lpos/gpos = local/global position, lrot/grot = local/global
 * rotation, quaternions are [x, y, z, w]. BVH is Y-up, ground plane (x, z), angles in degrees
 * in files and radians in memory unless a name says otherwise.
 */

export type Vec3 = [number, number, number];

/** Channel ids; CHANNEL_NAMES[id] is the BVH spelling. */
export const XPOS = 0;
export const YPOS = 1;
export const ZPOS = 2;
export const XROT = 3;
export const YROT = 4;
export const ZROT = 5;
export type ChannelId = 0 | 1 | 2 | 3 | 4 | 5;
export const CHANNEL_NAMES = [
  'Xposition',
  'Yposition',
  'Zposition',
  'Xrotation',
  'Yrotation',
  'Zrotation',
] as const;

export interface Joint {
  /** Exactly as written in the file (the whole rest of the line). Never used as a key. */
  readonly name: string;
  /** Index of the parent joint, -1 for a ROOT. Always parent < own index. */
  readonly parent: number;
  readonly offset: Vec3;
  /** Channels in the order listed in the file. Joints listing the same channels may share it. */
  readonly channels: readonly ChannelId[];
  /** Column of this joint's first channel in a frame row. */
  readonly channelStart: number;
  /** 1-based line of the JOINT/ROOT keyword. */
  readonly line: number;
}

export interface EndSite {
  /** Joint index this End Site hangs from. */
  readonly parent: number;
  readonly offset: Vec3;
  /** Display name: the parent's name + "_End" (End Sites are unnamed in BVH). */
  readonly name: string;
  readonly line: number;
}

/** A joint or End Site in file order: `order` lists them as the file does. */
export interface NodeRef {
  readonly kind: 'joint' | 'end';
  readonly index: number;
}

export interface Skeleton {
  /** File order; parents[j] < j so FK is one forward loop. */
  readonly joints: readonly Joint[];
  readonly endSites: readonly EndSite[];
  readonly order: readonly NodeRef[];
  /** Sum of all joints' channel counts: the width of a frame row. */
  readonly channelCount: number;
}

export interface Motion {
  readonly skeleton: Skeleton;
  readonly frameCount: number;
  /** Seconds per frame, as written in the file (> 0). */
  readonly frameTime: number;
  /** Raw channel values, F×C frame-major: i = f*C + c, C = skeleton.channelCount. Degrees for rotations. */
  readonly data: Float64Array;
}

/**
 * A motion in quaternion form, what the editing pipeline works on.
 * lrot: F×J×4, i = (f*J + j)*4, xyzw. lpos: F×J×3, i = (f*J + j)*3 — the joint's local
 * translation (OFFSET with each position channel replacing its axis, design §3).
 */
export interface Pose {
  readonly frameCount: number;
  readonly jointCount: number;
  readonly lrot: Float64Array;
  readonly lpos: Float64Array;
}

/** World transforms of every joint over a frame range [start, end). */
export interface WorldTransforms {
  readonly start: number;
  readonly end: number;
  readonly jointCount: number;
  /** (end-start)×J×3, i = ((f-start)*J + j)*3 */
  readonly gpos: Float64Array;
  /** (end-start)×J×4, i = ((f-start)*J + j)*4, xyzw */
  readonly grot: Float64Array;
}
