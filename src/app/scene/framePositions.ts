/**
 * World positions of every joint and End Site for one frame, the buffer SkeletonView draws:
 * (J+E)×3, i = node*3, joints first then End Sites. Per frame: one channel-row conversion
 * (core localFrame) and one FK call (paper eq. 1) into reused one-frame buffers, so
 * nothing the size of the clip is built when a recompute hands over a new motion.
 */
import type { Motion, Pose, WorldTransforms } from '../../core/motion/types';
import { endSitePositions, forwardKinematics } from '../../core/motion/fk';
import { channelLayout, localFrame, type ChannelLayout } from '../../core/motion/pose';

export class FramePositions {
  readonly motion: Motion;
  /** (J+E)×3, i = node*3; overwritten by every `evaluate`. */
  readonly positions: Float64Array;
  private readonly layout: ChannelLayout;
  /** One-frame pose: lrot J×4, lpos J×3. */
  private readonly pose: Pose;
  private world: WorldTransforms | undefined;
  /** E×3 End Site positions of the evaluated frame. */
  private readonly ends: Float64Array;
  private lastFrame = -1;

  constructor(motion: Motion) {
    this.motion = motion;
    const J = motion.skeleton.joints.length;
    const E = motion.skeleton.endSites.length;
    this.layout = channelLayout(motion.skeleton);
    this.pose = {
      frameCount: 1,
      jointCount: J,
      lrot: new Float64Array(J * 4),
      lpos: new Float64Array(J * 3),
    };
    this.positions = new Float64Array((J + E) * 3);
    this.ends = new Float64Array(E * 3);
  }

  get frameCount(): number {
    return this.motion.frameCount;
  }

  /** Evaluates frame (rounded, clamped to the clip) and returns the shared positions buffer. */
  evaluate(frame: number): Float64Array {
    const f = Math.max(0, Math.min(this.motion.frameCount - 1, Math.round(frame)));
    if (f === this.lastFrame) return this.positions;
    const skeleton = this.motion.skeleton;
    localFrame(skeleton, this.layout, this.motion.data, f, this.pose.lrot, this.pose.lpos, 0);
    this.world = forwardKinematics(skeleton, this.pose, 0, 1, this.world);
    endSitePositions(skeleton, this.world, this.ends);
    const J = skeleton.joints.length;
    const out = this.positions;
    const gpos = this.world.gpos;
    for (let i = 0; i < J * 3; i++) out[i] = gpos[i];
    for (let i = 0; i < this.ends.length; i++) out[J * 3 + i] = this.ends[i];
    this.lastFrame = f;
    return out;
  }
}
