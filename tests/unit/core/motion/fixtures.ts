/**
 * Hand-built Motion objects for the motion tests (no parser needed): a tiny description
 * turns into a Skeleton with channelStart, order and channelCount filled in.
 */
import type {
  ChannelId,
  EndSite,
  Joint,
  Motion,
  NodeRef,
  Skeleton,
  Vec3,
} from '../../../../src/core/motion/types';
import { CHANNEL_NAMES } from '../../../../src/core/motion/types';

export interface JointSpec {
  name: string;
  parent: number;
  offset: Vec3;
  channels: string[]; // BVH spellings, e.g. 'Zrotation'
  endSite?: Vec3;
}

export function makeSkeleton(specs: JointSpec[]): Skeleton {
  const joints: Joint[] = [];
  const endSites: EndSite[] = [];
  const order: NodeRef[] = [];
  let col = 0;
  specs.forEach((s, j) => {
    const channels = s.channels.map((c) => {
      const id = CHANNEL_NAMES.indexOf(c as (typeof CHANNEL_NAMES)[number]);
      if (id < 0) throw new Error(`bad channel ${c}`);
      return id as ChannelId;
    });
    joints.push({
      name: s.name,
      parent: s.parent,
      offset: s.offset,
      channels,
      channelStart: col,
      line: j + 1,
    });
    order.push({ kind: 'joint', index: j });
    col += channels.length;
    if (s.endSite) {
      order.push({ kind: 'end', index: endSites.length });
      endSites.push({ parent: j, offset: s.endSite, name: `${s.name}_End`, line: j + 1 });
    }
  });
  // File order is depth-first; the fixtures list joints so that End Sites follow their joint
  // directly, which matches a BVH written in this order only for chains. Good enough here.
  return { joints, endSites, order, channelCount: col };
}

export function makeMotion(skeleton: Skeleton, rows: number[][], frameTime = 1 / 30): Motion {
  const C = skeleton.channelCount;
  const data = new Float64Array(rows.length * C);
  rows.forEach((r, f) => {
    if (r.length !== C) throw new Error(`row ${f}: ${r.length} values, expected ${C}`);
    data.set(r, f * C);
  });
  return { skeleton, frameCount: rows.length, frameTime, data };
}

/**
 * Root (6 ch, ZXY) → Child (offset (0,2,0), ZXY) → Grand (offset (1,0,0), 6 channels whose
 * position channels repeat the OFFSET, like Bandai/Mixamo) → End Site (0,0,1).
 */
export function chainFixture(): Motion {
  const skeleton = makeSkeleton([
    {
      name: 'Root',
      parent: -1,
      offset: [0, 0, 0],
      channels: ['Xposition', 'Yposition', 'Zposition', 'Zrotation', 'Xrotation', 'Yrotation'],
    },
    {
      name: 'Child',
      parent: 0,
      offset: [0, 2, 0],
      channels: ['Zrotation', 'Xrotation', 'Yrotation'],
    },
    {
      name: 'Grand',
      parent: 1,
      offset: [1, 0, 0],
      channels: ['Xposition', 'Yposition', 'Zposition', 'Zrotation', 'Yrotation', 'Xrotation'],
      endSite: [0, 0, 1],
    },
  ]);
  return makeMotion(skeleton, [
    // root pos, root ZXY, child ZXY, grand pos (= OFFSET), grand ZYX
    [1, 2, 3, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0],
    [0, 0, 0, 0, 0, 90, 90, 0, 0, 1, 0, 0, 0, 0, 0],
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 0],
    [5, 1, -2, 30, -20, 45, 10, 20, -30, 1, 0, 0, 15, -25, 35],
  ]);
}
