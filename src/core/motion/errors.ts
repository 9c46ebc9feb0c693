/** Errors of the motion module: a kind, where (joint, frame when known) and a short reason. */

export type MotionErrorKind =
  | 'shapeMismatch' // a Pose / buffer does not fit the skeleton or frame range
  | 'frameOutOfRange' // a frame index outside the clip
  | 'badRange'; // a [start, end) range that is empty-inverted or outside the clip

export class MotionError extends Error {
  readonly kind: MotionErrorKind;
  readonly reason: string;
  readonly frame?: number;
  readonly joint?: number;
  constructor(
    kind: MotionErrorKind,
    reason: string,
    where: { frame?: number; joint?: number } = {},
  ) {
    const at = [
      where.frame !== undefined ? `frame ${where.frame}` : '',
      where.joint !== undefined ? `joint ${where.joint}` : '',
    ]
      .filter(Boolean)
      .join(', ');
    super(at ? `${at}: ${reason}` : reason);
    this.name = 'MotionError';
    this.kind = kind;
    this.reason = reason;
    this.frame = where.frame;
    this.joint = where.joint;
  }
}

/** Throws `badRange` unless 0 ≤ start ≤ end ≤ frameCount (integers). */
export function checkRange(start: number, end: number, frameCount: number): void {
  if (
    !Number.isInteger(start) ||
    !Number.isInteger(end) ||
    start < 0 ||
    end < start ||
    end > frameCount
  ) {
    throw new MotionError('badRange', `range [${start}, ${end}) is not inside [0, ${frameCount})`);
  }
}
