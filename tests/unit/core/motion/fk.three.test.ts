/**
 * Cross-check of our FK against three.js (BVHLoader + Bone world matrices) on real clips.
 * The conventions agree on CMU files (position channels only on the root, root OFFSET 0);
 * on Bandai files three.js ADDS child position channels to the OFFSET and doubles the bones,
 * while ours replaces the OFFSET axes (design §3) and keeps them.
 */
import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import * as THREE from 'three';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';
import { parseBvh } from '../../../../src/core/bvh/parse';
import { forwardKinematics, worldPositions } from '../../../../src/core/motion/fk';
import { poseFromMotion } from '../../../../src/core/motion/pose';

const MOCAP = path.resolve(__dirname, '../../../../../shared/mocap');
const HAVE_MOCAP = existsSync(MOCAP);
if (!HAVE_MOCAP) console.warn(`skipping three.js FK cross-check: ${MOCAP} is absent`);

function load(name: string) {
  const text = readFileSync(path.join(MOCAP, name), 'utf8');
  return { text, motion: parseBvh(text).motion, three: new BVHLoader().parse(text) };
}

/** World positions of every three.js bone (file order, End Sites included) at frame f. */
function threePositions(three: ReturnType<BVHLoader['parse']>, f: number): Float64Array {
  const bones = three.skeleton.bones;
  const tracks = new Map(three.clip.tracks.map((t) => [t.name, t]));
  for (const b of bones) {
    const pt = tracks.get(`${b.name}.position`);
    const qt = tracks.get(`${b.name}.quaternion`);
    if (pt === undefined || qt === undefined) continue; // End Sites keep their OFFSET
    b.position.fromArray(pt.values, f * 3);
    b.quaternion.fromArray(qt.values, f * 4);
  }
  bones[0].updateMatrixWorld(true);
  const out = new Float64Array(bones.length * 3);
  const v = new THREE.Vector3();
  bones.forEach((b, k) => {
    b.getWorldPosition(v);
    out.set([v.x, v.y, v.z], k * 3);
  });
  return out;
}

function heightAt(pos: Float64Array, K: number, k0 = 0): number {
  let lo = Infinity,
    hi = -Infinity;
  for (let k = 0; k < K; k++) {
    lo = Math.min(lo, pos[(k0 + k) * 3 + 1]);
    hi = Math.max(hi, pos[(k0 + k) * 3 + 1]);
  }
  return hi - lo;
}

describe.skipIf(!HAVE_MOCAP)('FK equals three.js on CMU clips', () => {
  it.each(['cmu_16_11.bvh', 'cmu_131_01.bvh', 'cmu_01_01.bvh'])('%s', (name) => {
    const { motion, three } = load(name);
    const K = motion.skeleton.order.length;
    expect(three.skeleton.bones.length).toBe(K);
    const F = motion.frameCount;
    const ours = worldPositions(motion, 0, F);
    const frames = [0, 1, Math.floor(F / 4), Math.floor(F / 2), Math.floor((3 * F) / 4), F - 1];
    for (const f of frames) {
      const ref = threePositions(three, f);
      const height = heightAt(ref, K);
      expect(height).toBeGreaterThan(10); // a person in CMU units (≈ 5.6 cm per unit)
      let maxErr = 0;
      for (let i = 0; i < K * 3; i++)
        maxErr = Math.max(maxErr, Math.abs(ref[i] - ours[f * K * 3 + i]));
      // three.js keeps its tracks in Float32Array: ~1e-7 relative is its own rounding.
      expect(maxErr).toBeLessThan(1e-6 * height);
    }
  });
});

describe.skipIf(!HAVE_MOCAP)('position channels on a Bandai clip', () => {
  it('three.js doubles the bones; ours keeps every bone at |OFFSET| in every frame', () => {
    const { motion, three } = load('bandai2_walk_normal_001.bvh');
    const { skeleton } = motion;
    const J = skeleton.joints.length;
    const F = motion.frameCount;
    const world = forwardKinematics(skeleton, poseFromMotion(motion), 0, F);
    const hips = skeleton.joints.findIndex((j) => j.name === 'Hips');
    expect(hips).toBe(1);
    const nodeOfJoint = skeleton.order.flatMap((n, k) => (n.kind === 'joint' ? [k] : []));
    const ref0 = threePositions(three, 0);
    let doubled = 0,
      checked = 0;
    for (let j = 0; j < J; j++) {
      const p = skeleton.joints[j].parent;
      if (p < 0 || j === hips) continue; // the root and the travelling Hips have animated positions
      const len = Math.hypot(...skeleton.joints[j].offset);
      if (len < 1e-9) continue;
      for (let f = 0; f < F; f++) {
        const a = (f * J + j) * 3,
          b = (f * J + p) * 3;
        const d = Math.hypot(
          world.gpos[a] - world.gpos[b],
          world.gpos[a + 1] - world.gpos[b + 1],
          world.gpos[a + 2] - world.gpos[b + 2],
        );
        expect(Math.abs(d - len)).toBeLessThan(1e-9 * Math.max(1, len));
      }
      const ka = nodeOfJoint[j],
        kb = nodeOfJoint[p];
      const d3 = Math.hypot(
        ref0[ka * 3] - ref0[kb * 3],
        ref0[ka * 3 + 1] - ref0[kb * 3 + 1],
        ref0[ka * 3 + 2] - ref0[kb * 3 + 2],
      );
      checked++;
      if (Math.abs(d3 / len - 2) < 1e-3) doubled++;
    }
    expect(checked).toBeGreaterThan(15);
    expect(doubled).toBe(checked);
  });
});
