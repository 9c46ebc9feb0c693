export { BvhError, type BvhErrorKind, type BvhWarning, type BvhErrorLocation } from './errors';
export {
  parseBvh,
  DEFAULT_PARSE_LIMITS,
  MIN_FRAME_TIME,
  MAX_FRAME_TIME,
  type ParseLimits,
  type ParseOptions,
  type ParseResult,
} from './parse';
export { writeBvh, DEFAULT_WRITE_PRECISION, type WriteOptions } from './write';
export { decodeBvhBytes, type DecodedBvh } from './decode';
