/** The edit document (design §7): build, validate, encode for links. */

export { DocError } from './errors';
export type { DocErrorKind } from './errors';
export {
  defaultDocument,
  documentsEqual,
  sameSource,
  unwalked,
  walkedOf,
  withMethod,
  withMove,
  withParams,
  withSource,
} from './document';
export { DOC_LIMITS, validateDocument, validateParams, validateSource } from './validate';
export {
  MAX_DECODED_BYTES,
  MAX_ENCODED_CHARS,
  decodeDocument,
  encodeDocument,
  fromBase64Url,
  toBase64Url,
} from './encode';
export { sha256Hex } from './sha256';
