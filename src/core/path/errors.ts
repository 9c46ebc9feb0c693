/** Errors of the path module: a kind and a short reason. */

export type PathErrorKind =
  | 'tooFewControls' // N < 2 editing control points
  | 'tooFewFrames'; // fewer frames than control points

export class PathError extends Error {
  readonly kind: PathErrorKind;
  readonly reason: string;
  constructor(kind: PathErrorKind, reason: string) {
    super(reason);
    this.name = 'PathError';
    this.kind = kind;
    this.reason = reason;
  }
}
