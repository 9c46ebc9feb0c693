/**
 * glTF binary export of the edited motion (three.js GLTFExporter): one node per joint and
 * End Site, animated with a quaternion track per joint and a translation track per joint
 * that has position channels. Joint names may hold '.', ':', '[', spaces… which three's
 * track-name parser would misread, so every node is named by index plus a sanitized form
 * of the name (`j3_Left_UpLeg`); the original names are kept in the node's extras.
 */
import * as THREE from 'three';
import { GLTFExporter } from 'three/addons/exporters/GLTFExporter.js';
import type { Motion } from '../../core/motion/types';
import { poseFromMotion } from '../../core/motion/pose';

/** Node name of joint j: index-based, safe for PropertyBinding. */
export function glbJointName(index: number, name: string): string {
  const safe = THREE.PropertyBinding.sanitizeNodeName(name)
    .replace(/[^\w-]/g, '_')
    .slice(0, 48);
  return `j${index}_${safe}`;
}

/** Builds the node tree and the AnimationClip; exported for tests of names and track shape. */
export function buildGlbScene(
  motion: Motion,
  metresPerUnit: number,
  clipName: string,
): { root: THREE.Group; clip: THREE.AnimationClip } {
  const { skeleton } = motion;
  const pose = poseFromMotion(motion);
  const J = skeleton.joints.length;
  const F = motion.frameCount;
  const root = new THREE.Group();
  root.name = 'footpath';
  root.scale.setScalar(metresPerUnit);
  const nodes: THREE.Object3D[] = [];
  for (let j = 0; j < J; j++) {
    const joint = skeleton.joints[j];
    const node = new THREE.Bone();
    node.name = glbJointName(j, joint.name);
    node.userData = { bvhName: joint.name };
    node.position.set(pose.lpos[j * 3], pose.lpos[j * 3 + 1], pose.lpos[j * 3 + 2]);
    node.quaternion.set(
      pose.lrot[j * 4],
      pose.lrot[j * 4 + 1],
      pose.lrot[j * 4 + 2],
      pose.lrot[j * 4 + 3],
    );
    (joint.parent >= 0 ? nodes[joint.parent] : root).add(node);
    nodes.push(node);
  }
  skeleton.endSites.forEach((end, e) => {
    const node = new THREE.Bone();
    node.name = `e${e}_${glbJointName(end.parent, skeleton.joints[end.parent].name)}_end`;
    node.position.set(end.offset[0], end.offset[1], end.offset[2]);
    nodes[end.parent].add(node);
  });
  const times = new Float32Array(F);
  for (let f = 0; f < F; f++) times[f] = f * motion.frameTime;
  const tracks: THREE.KeyframeTrack[] = [];
  for (let j = 0; j < J; j++) {
    const q = new Float32Array(F * 4); // F×4, i = f*4
    const p = new Float32Array(F * 3); // F×3, i = f*3
    for (let f = 0; f < F; f++) {
      const i = (f * J + j) * 4;
      q[f * 4] = pose.lrot[i];
      q[f * 4 + 1] = pose.lrot[i + 1];
      q[f * 4 + 2] = pose.lrot[i + 2];
      q[f * 4 + 3] = pose.lrot[i + 3];
      const k = (f * J + j) * 3;
      p[f * 3] = pose.lpos[k];
      p[f * 3 + 1] = pose.lpos[k + 1];
      p[f * 3 + 2] = pose.lpos[k + 2];
    }
    const name = nodes[j].name;
    tracks.push(new THREE.QuaternionKeyframeTrack(`${name}.quaternion`, times, q));
    const joint = skeleton.joints[j];
    if (joint.channels.some((c) => c <= 2))
      tracks.push(new THREE.VectorKeyframeTrack(`${name}.position`, times, p));
  }
  const clip = new THREE.AnimationClip(clipName, F > 0 ? (F - 1) * motion.frameTime : 0, tracks);
  return { root, clip };
}

export async function exportGlb(
  motion: Motion,
  metresPerUnit: number,
  clipName: string,
): Promise<ArrayBuffer> {
  const { root, clip } = buildGlbScene(motion, metresPerUnit, clipName);
  const exporter = new GLTFExporter();
  const out = await exporter.parseAsync(root, { binary: true, animations: [clip] });
  if (!(out instanceof ArrayBuffer)) throw new Error('GLTFExporter did not return a binary glTF');
  return out;
}
