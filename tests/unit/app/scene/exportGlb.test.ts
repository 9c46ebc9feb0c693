import { describe, expect, it } from 'vitest';
import * as THREE from 'three';
import { buildGlbScene, glbJointName } from '../../../../src/app/scene/exportGlb';
import type { Motion, Skeleton } from '../../../../src/core/motion/types';

/** Three joints whose names would break three.js track parsing, and one End Site. */
function awkwardMotion(): Motion {
  const names = ['Hips.root', 'mixamorig:Left Leg[0]', 'toe/end .x'];
  const skeleton: Skeleton = {
    joints: [
      {
        name: names[0],
        parent: -1,
        offset: [0, 0, 0],
        channels: [0, 1, 2, 5, 3, 4],
        channelStart: 0,
        line: 2,
      },
      {
        name: names[1],
        parent: 0,
        offset: [1, 0, 0],
        channels: [5, 3, 4],
        channelStart: 6,
        line: 6,
      },
      {
        name: names[2],
        parent: 1,
        offset: [0, -2, 0],
        channels: [5, 3, 4],
        channelStart: 9,
        line: 10,
      },
    ],
    endSites: [{ parent: 2, offset: [0, 0, 0.5], name: `${names[2]}_End`, line: 14 }],
    order: [
      { kind: 'joint', index: 0 },
      { kind: 'joint', index: 1 },
      { kind: 'joint', index: 2 },
      { kind: 'end', index: 0 },
    ],
    channelCount: 12,
  };
  // F×C, i = f*C + c: the root walks along x, the leg bends 0°, 30°.
  const data = new Float64Array([
    0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 1, 0, 0, 0, 90, 0, 30, 0, 0, 0, 0,
  ]);
  return { skeleton, frameCount: 2, frameTime: 0.5, data };
}

describe('glb export scene', () => {
  it('names nodes by index so every track resolves to its own node', () => {
    const motion = awkwardMotion();
    const { root, clip } = buildGlbScene(motion, 0.01, 'clip');
    const jointNodes = motion.skeleton.joints.map((j, i) => glbJointName(i, j.name));
    expect(new Set(jointNodes).size).toBe(3);
    for (const track of clip.tracks) {
      const binding = THREE.PropertyBinding.parseTrackName(track.name);
      const node = THREE.PropertyBinding.findNode(root, binding.nodeName);
      expect(node, track.name).toBeTruthy();
      expect(jointNodes).toContain((node as THREE.Object3D).name);
      expect(['quaternion', 'position']).toContain(binding.propertyName);
    }
    // One rotation track per joint, a translation track only for the root (position channels).
    expect(clip.tracks.filter((t) => t.name.endsWith('.quaternion'))).toHaveLength(3);
    expect(clip.tracks.filter((t) => t.name.endsWith('.position'))).toHaveLength(1);
    // The original names survive in userData; the End Site is a child of the last joint.
    const leg = root.getObjectByName(jointNodes[1])!;
    expect(leg.userData.bvhName).toBe('mixamorig:Left Leg[0]');
    expect(root.getObjectByName(jointNodes[2])!.children).toHaveLength(1);
    expect(root.scale.x).toBeCloseTo(0.01, 12);
  });

  it('keys every frame at its time with the pose of that frame', () => {
    const motion = awkwardMotion();
    const { clip } = buildGlbScene(motion, 1, 'clip');
    expect(clip.duration).toBeCloseTo(0.5, 12);
    const position = clip.tracks.find((t) => t.name.endsWith('.position'))!;
    expect(Array.from(position.times)).toEqual([0, 0.5]);
    expect(Array.from(position.values)).toEqual([0, 1, 0, 2, 1, 0]);
    // Leg: 30° about X in frame 1 → quaternion (sin 15°, 0, 0, cos 15°).
    const leg = clip.tracks.find(
      (t) => t.name.startsWith('j1_') && t.name.endsWith('.quaternion'),
    )!;
    expect(leg.values[4]).toBeCloseTo(Math.sin(Math.PI / 12), 6);
    expect(leg.values[7]).toBeCloseTo(Math.cos(Math.PI / 12), 6);
    // Nothing non-finite anywhere.
    for (const t of clip.tracks) for (const v of t.values) expect(Number.isFinite(v)).toBe(true);
  });
});
