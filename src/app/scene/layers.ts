/**
 * three.js layers of the split compare view: each half renders the shared objects (layer 0:
 * grid, original path and prints, handles, the editing spline) plus its own method's. In the
 * ghost view every layer is drawn at once.
 */
import type * as THREE from 'three';

/** The document's method: skeleton, edited path and prints, the target band, splice marks. */
export const LAYER_MAIN = 1;
/** The compare method: the ghost skeleton and its root path. */
export const LAYER_COMPARE = 2;

/** Puts an object and all its descendants on one layer (layers do not inherit). */
export function onLayer<T extends THREE.Object3D>(object: T, layer: number): T {
  object.traverse((o) => o.layers.set(layer));
  return object;
}
