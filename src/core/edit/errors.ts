/** Errors of the edit pipeline: a kind, where (handle or frame when known) and a short reason. */

export type EditErrorKind =
  | 'handleOutOfRange' // a move names a handle outside [0, N)
  | 'duplicateHandle' // two moves for one handle
  | 'badMove' // a move with a non-finite displacement
  | 'controlsMismatch' // doc.params.controls ≠ analysis.params.controls: re-analyse first
  | 'badMotion' // the analysis does not fit its motion
  | 'noTravel' // a handle moved on in-place motion (analysis.inPlace): no path to edit
  | 'notInPlace' // withRootTravel of a clip that travels already
  | 'badLoops'; // withRootTravel: a loop count out of range, or a clip that is no seamless cycle

export class EditError extends Error {
  readonly kind: EditErrorKind;
  readonly reason: string;
  readonly handle?: number;
  readonly frame?: number;
  constructor(
    kind: EditErrorKind,
    reason: string,
    where: { handle?: number; frame?: number } = {},
  ) {
    const at = [
      where.handle !== undefined ? `handle ${where.handle}` : '',
      where.frame !== undefined ? `frame ${where.frame}` : '',
    ]
      .filter(Boolean)
      .join(', ');
    super(at ? `${at}: ${reason}` : reason);
    this.name = 'EditError';
    this.kind = kind;
    this.reason = reason;
    this.handle = where.handle;
    this.frame = where.frame;
  }
}
