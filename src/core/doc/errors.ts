/** Errors for untrusted edit documents (design §7): a kind, the path of the bad field, a reason. */

export type DocErrorKind =
  /** The encoded form is not base64url, or does not inflate. */
  | 'encoding'
  /** Compressed or decompressed size over the limit. */
  | 'size'
  /** Not JSON. */
  | 'json'
  /** Missing, unknown or forbidden field, or wrong type / out of range value. */
  | 'schema'
  /** A `v` this build does not read. */
  | 'version';

export class DocError extends Error {
  override readonly name = 'DocError';
  constructor(
    readonly kind: DocErrorKind,
    /** Where in the document, e.g. `moves[2].dx`; '' for the whole input. */
    readonly path: string,
    readonly reason: string,
  ) {
    super(path === '' ? reason : `${path}: ${reason}`);
  }
}
