/**
 * BVH reader: one pass over the text with a char-code scanner, an explicit joint stack (no
 * recursion, so a 10,000-deep chain is fine) and the frame values written straight into one
 * Float64Array that grows by doubling (never sized from the declared `Frames:` alone).
 *
 * What it stores is what the file says: OFFSETs and channel values exactly as read (rotations in
 * degrees). It does NOT apply the convention that a joint's position channels replace its OFFSET
 * on their axes (design §3, paper §2.1); forward kinematics does that.
 *
 * Rules (issue 6): line breaks are CRLF, LF or a lone CR; keywords are case-insensitive; tokens are
 * separated by runs of spaces or tabs; a UTF-8 BOM is skipped; UTF-16 text is refused with
 * "save it as UTF-8". Names are the whole rest of the ROOT/JOINT line (only the spaces and tabs
 * around it are dropped), kept exactly. Several ROOTs are read, each with parent -1. Every
 * rejected file raises one `BvhError`; oddities of accepted files come back as warnings.
 */
import { BvhError, lineExcerpt, quote, type BvhErrorKind, type BvhWarning } from './errors';
import { describeBadNumber, POW10, scanNumber, scanned } from './number';
import type { ChannelId, EndSite, Joint, Motion, NodeRef, Skeleton, Vec3 } from '../motion/types';
import { CHANNEL_NAMES } from '../motion/types';

/** Limits checked before anything is allocated for them. */
export interface ParseLimits {
  /** Longest text, in UTF-16 code units (≈ bytes for ASCII files). */
  readonly maxBytes: number;
  readonly maxJoints: number;
  /** Deepest nesting of joints (a ROOT is depth 1; End Sites do not count). */
  readonly maxDepth: number;
  /** Most frame values (frames × channels) held in memory: 8 bytes each. */
  readonly maxValues: number;
}

export const DEFAULT_PARSE_LIMITS: ParseLimits = {
  maxBytes: 512 * 1024 * 1024,
  maxJoints: 10_000,
  maxDepth: 10_000,
  maxValues: 100_000_000,
};

/** Accepted Frame Time range in seconds: above 0 and at most 10 s per frame. */
export const MIN_FRAME_TIME = 1e-6;
export const MAX_FRAME_TIME = 10;

export interface ParseOptions {
  readonly limits?: Partial<ParseLimits>;
  /** Called with the fraction of the text read so far (0..1), every few MB and once at the end. */
  onProgress?(fraction: number): void;
}

export interface ParseResult {
  readonly motion: Motion;
  readonly warnings: BvhWarning[];
}

/** Characters between two progress reports. */
const PROGRESS_STEP = 4 * 1024 * 1024;

// Char codes: 9 tab, 10 LF, 13 CR, 32 space, 123 '{', 125 '}', 58 ':'.

/**
 * An open node on the stack is a number, not an object (a 10,000-deep chain holds them all at
 * once): a joint index, or `~index` (negative) for an End Site. Its progress is a bit set.
 */
const HAS_OFFSET = 1;
const HAS_CHANNELS = 2;
const HAS_CHILDREN = 4;

/**
 * Joints and End Sites are built once, in their final form, and filled in as their lines are
 * read: per-joint drafts copied at the end cost a third of the hierarchy's memory.
 */
type Writable<T> = { -readonly [K in keyof T]: T[K] };

/**
 * Placeholders until OFFSET and CHANNELS are read. Never handed out: a node closed without
 * them is an error, and MOTION is only read once every node is closed.
 */
const NO_OFFSET: Vec3 = [0, 0, 0];
const NO_CHANNELS: readonly ChannelId[] = [];

/** Parses BVH text into a Motion. Throws `BvhError` (and nothing else) on a bad file. */
export function parseBvh(text: string, options: ParseOptions = {}): ParseResult {
  return new Reader(text, options).read();
}

class Reader {
  private readonly text: string;
  private readonly end: number;
  private readonly limits: ParseLimits;
  private readonly onProgress: ((fraction: number) => void) | undefined;
  private pos = 0;
  /** 1-based line of `pos`. */
  private line = 1;
  /** Index of the first character of the current line. */
  private lineStart = 0;
  private readonly warnings: BvhWarning[] = [];
  private readonly joints: Writable<Joint>[] = [];
  private readonly endSites: Writable<EndSite>[] = [];
  private readonly order: NodeRef[] = [];
  /**
   * Open nodes [0, depth), innermost last (see HAS_OFFSET), and each one's progress bits. Typed
   * arrays grown by doubling: a deep chain's stack then lives off the JS heap, where it does not
   * push the GC into copying every joint read so far.
   */
  private openNodes = new Int32Array(64);
  private openFlags = new Uint8Array(64);
  private depth = 0;
  /** Scratch for one CHANNELS line. */
  private readonly channelScratch: ChannelId[] = [0, 0, 0, 0, 0, 0];
  /**
   * One array per distinct channel list, shared by the joints that list it (a file has a few:
   * a 10,000-joint chain would otherwise hold 10,000 copies of "Zrotation Xrotation Yrotation").
   * Keyed by the ids as base-8 digits (id + 1 each, so lists of different lengths differ).
   */
  private readonly channelLists = new Map<number, readonly ChannelId[]>();
  private channelCount = 0;

  constructor(text: string, options: ParseOptions) {
    this.text = text;
    this.end = text.length;
    this.limits = { ...DEFAULT_PARSE_LIMITS, ...options.limits };
    this.onProgress = options.onProgress;
  }

  read(): ParseResult {
    if (this.end > this.limits.maxBytes) {
      this.fail(
        'limit',
        `file is ${formatSize(this.end)}, more than the ${formatSize(this.limits.maxBytes)} limit`,
      );
    }
    this.checkEncoding();
    this.readHierarchy();
    const { frameCount, frameTime, data } = this.readMotion();
    const skeleton = this.buildSkeleton();
    this.onProgress?.(1);
    return { motion: { skeleton, frameCount, frameTime, data }, warnings: this.warnings };
  }

  // ---------------------------------------------------------------------------------------------
  // Errors and low-level scanning

  private fail(kind: BvhErrorKind, reason: string, at = this.pos, valueIndex?: number): never {
    // Errors are reported on the line holding `at`; `at` is never before lineStart.
    const column = Math.max(1, at - this.lineStart + 1);
    throw new BvhError(kind, reason, {
      line: this.line,
      column,
      ...(valueIndex !== undefined ? { valueIndex } : {}),
      excerpt: lineExcerpt(this.text, this.lineStart, column),
    });
  }

  private warn(line: number, message: string): void {
    this.warnings.push({ line, message: `line ${line}: ${message}` });
  }

  private checkEncoding(): void {
    const text = this.text;
    if (this.end === 0) this.fail('eof', 'the file is empty');
    const c0 = text.charCodeAt(0);
    if (c0 === 0xfeff) {
      this.pos = 1;
      this.lineStart = 1;
    }
    const a = text.charCodeAt(this.pos);
    const b = text.charCodeAt(this.pos + 1);
    // UTF-16 read as UTF-8 starts with two U+FFFD (bytes FF FE) or has NULs between the letters;
    // read as Latin-1 it starts with "ÿþ" or "þÿ".
    if (
      a === 0 ||
      b === 0 ||
      (a === 0xfffd && b === 0xfffd) ||
      (a === 0xff && b === 0xfe) ||
      (a === 0xfe && b === 0xff)
    ) {
      this.fail('encoding', 'this looks like UTF-16 text: save it as UTF-8');
    }
    if (a === 0xfffd) this.fail('encoding', 'not a text file (or not UTF-8): save it as UTF-8');
  }

  /** Skips spaces, tabs and line breaks, counting lines. */
  private skipBlank(): void {
    const text = this.text;
    let p = this.pos;
    for (;;) {
      const c = text.charCodeAt(p);
      if (c === 32 || c === 9) {
        p++;
      } else if (c === 10) {
        p++;
        this.line++;
        this.lineStart = p;
      } else if (c === 13) {
        p++;
        if (text.charCodeAt(p) === 10) p++;
        this.line++;
        this.lineStart = p;
      } else {
        break;
      }
    }
    this.pos = p;
  }

  /** Skips spaces and tabs on the current line. */
  private skipInline(): void {
    const text = this.text;
    let p = this.pos;
    let c = text.charCodeAt(p);
    while (c === 32 || c === 9) c = text.charCodeAt(++p);
    this.pos = p;
  }

  private atLineEnd(): boolean {
    const c = this.text.charCodeAt(this.pos);
    return c === 10 || c === 13 || c !== c;
  }

  /** End of the token at `pos`: braces are one-character tokens, others run to a blank. */
  private tokenEnd(p = this.pos): number {
    const text = this.text;
    let c = text.charCodeAt(p);
    if (c === 123 || c === 125) return p + 1;
    while (!(c === 32 || c === 9 || c === 10 || c === 13 || c !== c || c === 123 || c === 125)) {
      c = text.charCodeAt(++p);
    }
    return p;
  }

  /** A token for messages, at most 40 characters. */
  private tokenText(a: number, b = this.rawTokenEnd(a)): string {
    return b - a > 40 ? this.text.slice(a, a + 39) + '…' : this.text.slice(a, b);
  }

  /** End of a blank-separated token (braces included), for quoting bad numbers. */
  private rawTokenEnd(p: number): number {
    const text = this.text;
    let c = text.charCodeAt(p);
    while (!(c === 32 || c === 9 || c === 10 || c === 13 || c !== c)) c = text.charCodeAt(++p);
    return p;
  }

  private is(a: number, b: number, keyword: string): boolean {
    return isKeyword(this.text, a, b, keyword);
  }

  /** Consumes the line break at `pos` (or accepts the end of the text). */
  private newline(): void {
    const text = this.text;
    const c = text.charCodeAt(this.pos);
    if (c === 13) {
      this.pos++;
      if (text.charCodeAt(this.pos) === 10) this.pos++;
    } else if (c === 10) {
      this.pos++;
    } else {
      return;
    }
    this.line++;
    this.lineStart = this.pos;
  }

  /** Requires the rest of the line to be blank, then consumes the line break. */
  private endLine(after: string): void {
    this.skipInline();
    if (!this.atLineEnd()) {
      this.fail('syntax', `unexpected ${quote(this.tokenText(this.pos))} after ${after}`);
    }
    this.newline();
  }

  /** Reads a number on the current line (header use). */
  private readNumber(what: string, kind: BvhErrorKind = 'syntax'): number {
    this.skipInline();
    if (this.atLineEnd()) {
      this.fail(this.pos >= this.end ? 'eof' : kind, `${what}: missing number`);
    }
    const q = scanNumber(this.text, this.pos);
    if (q < 0) {
      this.fail('number', `${what}: ${describeBadNumber(this.tokenText(this.pos))}`);
    }
    const v = scanned[0]!;
    if (!Number.isFinite(v)) {
      this.fail('number', `${what}: ${describeBadNumber(this.tokenText(this.pos))}`);
    }
    this.pos = q;
    return v;
  }

  /** Reads a whole non-negative number of at most 15 digits on the current line. */
  private readCount(what: string, kind: BvhErrorKind): number {
    this.skipInline();
    const text = this.text;
    const a = this.pos;
    if (this.atLineEnd()) this.fail(this.pos >= this.end ? 'eof' : kind, `${what}: missing count`);
    let p = a;
    let c = text.charCodeAt(p);
    let v = 0;
    while (c >= 48 && c <= 57) {
      v = v * 10 + (c - 48);
      c = text.charCodeAt(++p);
    }
    const b = this.rawTokenEnd(a);
    if (p === a || p !== b) {
      this.fail(kind, `${what} must be a whole number, found ${quote(this.tokenText(a))}`);
    }
    if (p - a > 15) this.fail('limit', `${what} ${this.tokenText(a)} is too large`);
    this.pos = p;
    return v;
  }

  // ---------------------------------------------------------------------------------------------
  // HIERARCHY

  private readHierarchy(): void {
    this.skipBlank();
    if (this.pos >= this.end) this.fail('eof', 'the file has no HIERARCHY');
    let a = this.pos;
    let b = this.tokenEnd();
    if (!this.is(a, b, 'HIERARCHY')) {
      this.fail('syntax', `expected HIERARCHY, found ${quote(this.tokenText(a))}`);
    }
    this.pos = b;
    this.endLine('HIERARCHY');

    /** Set after ROOT/JOINT/End Site until its `{`. */
    let awaitingBrace = false;
    for (;;) {
      this.skipBlank();
      if (this.pos >= this.end) this.failEof(awaitingBrace);
      a = this.pos;
      b = this.tokenEnd();
      const depth = this.depth;
      const top = depth > 0 ? this.openNodes[depth - 1]! : undefined;
      const topFlags = depth > 0 ? this.openFlags[depth - 1]! : 0;
      if (awaitingBrace) {
        if (this.text.charCodeAt(a) !== 123) {
          this.fail('structure', `expected { after ${this.describeNode(top!)}`);
        }
        this.pos = b;
        awaitingBrace = false;
        continue;
      }
      const c = this.text.charCodeAt(a);
      if (c === 125) {
        if (top === undefined) this.fail('structure', 'extra }: no joint is open here');
        this.closeNode(top, topFlags);
        this.pos = b;
        continue;
      }
      if (c === 123) this.fail('structure', 'unexpected {');
      const keyword = hierarchyKeyword(this.text, a, b);
      if (keyword === ROOT) {
        if (top !== undefined) {
          this.fail('structure', `ROOT inside ${this.describeNode(top)}: missing } before it?`);
        }
        this.pos = b;
        this.openJoint(-1, a);
        awaitingBrace = true;
      } else if (keyword === JOINT) {
        const parent = this.parentFor(top, topFlags, 'JOINT');
        this.pos = b;
        this.openJoint(parent, a);
        awaitingBrace = true;
      } else if (keyword === END_SITE) {
        const parent = this.parentFor(top, topFlags, 'End Site');
        this.pos = b;
        if (b - a === 3) {
          this.skipInline();
          const sa = this.pos;
          const sb = this.tokenEnd();
          if (!this.is(sa, sb, 'SITE')) {
            this.fail('syntax', `expected "End Site", found ${quote(this.tokenText(a))}`);
          }
          this.pos = sb;
        }
        this.skipInline();
        if (!this.atLineEnd() && this.text.charCodeAt(this.pos) !== 123) {
          this.fail('syntax', `unexpected ${quote(this.tokenText(this.pos))} after End Site`);
        }
        this.openEndSite(parent);
        awaitingBrace = true;
      } else if (keyword === OFFSET) {
        if (top === undefined) this.fail('structure', 'OFFSET outside any joint');
        if (topFlags & HAS_OFFSET) {
          this.fail('structure', `second OFFSET in ${this.describeNode(top)}`);
        }
        if (topFlags & HAS_CHILDREN) {
          this.fail(
            'structure',
            `OFFSET of ${this.describeNode(top)} must come before its children`,
          );
        }
        this.pos = b;
        const x = this.readNumber('OFFSET x');
        const y = this.readNumber('OFFSET y');
        const z = this.readNumber('OFFSET z');
        // Made from the values read: filling a [0, 0, 0] in would reallocate it as doubles.
        const offset: Vec3 = [x, y, z];
        if (top >= 0) this.joints[top]!.offset = offset;
        else this.endSites[~top]!.offset = offset;
        this.openFlags[depth - 1] = topFlags | HAS_OFFSET;
        this.skipInline();
        if (!this.atLineEnd() && this.text.charCodeAt(this.pos) !== 125) {
          if (scanNumber(this.text, this.pos) >= 0) {
            this.fail('syntax', 'OFFSET has more than 3 numbers');
          }
          this.fail('syntax', `unexpected ${quote(this.tokenText(this.pos))} after OFFSET`);
        }
      } else if (keyword === CHANNELS) {
        if (top === undefined) this.fail('structure', 'CHANNELS outside any joint');
        if (top < 0) this.fail('structure', 'an End Site cannot have CHANNELS');
        if (topFlags & HAS_CHANNELS) {
          this.fail('channels', `second CHANNELS in ${this.describeNode(top)}`);
        }
        if (topFlags & HAS_CHILDREN) {
          this.fail(
            'channels',
            `CHANNELS of ${this.describeNode(top)} must come before its children`,
          );
        }
        this.pos = b;
        this.readChannels(this.joints[top]!);
        this.openFlags[depth - 1] = topFlags | HAS_CHANNELS;
      } else if (keyword === MOTION) {
        if (top !== undefined) {
          this.fail('structure', `MOTION inside ${this.describeNode(top)}: missing }?`);
        }
        if (this.joints.length === 0) this.fail('structure', 'no ROOT before MOTION');
        this.pos = b;
        this.endLine('MOTION');
        return;
      } else {
        const found = quote(this.tokenText(a));
        if (top === undefined) {
          this.fail('syntax', `expected ROOT or MOTION, found ${found}`);
        }
        this.fail('syntax', `unexpected ${found} in ${this.describeNode(top)}`);
      }
    }
  }

  private failEof(awaitingBrace: boolean): never {
    const depth = this.depth;
    if (awaitingBrace) {
      const top = this.openNodes[depth - 1]!;
      this.fail('eof', `unexpected end of file after ${this.describeNode(top)}, expecting {`);
    }
    if (depth === 0) {
      this.fail('eof', 'unexpected end of file: expected ROOT or MOTION');
    }
    const top = this.openNodes[depth - 1]!;
    const flags = this.openFlags[depth - 1]!;
    const expecting =
      top < 0
        ? flags & HAS_OFFSET
          ? '}'
          : 'OFFSET'
        : !(flags & HAS_OFFSET)
          ? 'OFFSET'
          : !(flags & HAS_CHANNELS)
            ? 'CHANNELS'
            : 'JOINT, End Site or }';
    this.fail('eof', `unexpected end of file in ${this.describeNode(top)}, expecting ${expecting}`);
  }

  /** `node`: a joint index, or `~index` for an End Site (see HAS_OFFSET). */
  private describeNode(node: number): string {
    if (node >= 0) {
      const j = this.joints[node]!;
      return `${j.parent < 0 ? 'ROOT' : 'joint'} ${quoteName(j.name)} (line ${j.line})`;
    }
    const endSite = this.endSites[~node]!;
    const parent = this.joints[endSite.parent]!;
    return `the End Site of ${quoteName(parent.name)} (line ${endSite.line})`;
  }

  /** The joint a new JOINT or End Site hangs from; the open node must be a complete joint. */
  private parentFor(top: number | undefined, topFlags: number, what: string): number {
    if (top === undefined) this.fail('structure', `${what} outside any ROOT`);
    if (top < 0) {
      this.fail(
        'structure',
        `an End Site cannot have children (${what} inside ${this.describeNode(top)})`,
      );
    }
    if (!(topFlags & HAS_OFFSET))
      this.fail('structure', `${this.describeNode(top)} has no OFFSET before its children`);
    if (!(topFlags & HAS_CHANNELS)) {
      this.fail('channels', `${this.describeNode(top)} has no CHANNELS line before its children`);
    }
    this.openFlags[this.depth - 1] = topFlags | HAS_CHILDREN;
    return top;
  }

  private checkDepth(): void {
    if (this.depth + 1 > this.limits.maxDepth) {
      this.fail('limit', `the hierarchy is deeper than the ${this.limits.maxDepth}-level limit`);
    }
  }

  private openJoint(parent: number, keywordAt: number): void {
    if (this.joints.length + 1 > this.limits.maxJoints) {
      this.fail('limit', `more than ${this.limits.maxJoints} joints`, keywordAt);
    }
    this.checkDepth();
    // The name is the rest of the line, without the blanks around it.
    this.skipInline();
    const text = this.text;
    const a = this.pos;
    let p = a;
    let c = text.charCodeAt(p);
    while (!(c === 10 || c === 13 || c !== c)) c = text.charCodeAt(++p);
    let b = p;
    c = text.charCodeAt(b - 1);
    while (b > a && (c === 32 || c === 9)) c = text.charCodeAt(--b - 1);
    const name = text.slice(a, b);
    this.pos = p;
    const line = this.line;
    const index = this.joints.length;
    if (name.length === 0) this.warn(line, `joint ${index} has no name`);
    this.joints.push({
      name,
      parent,
      offset: NO_OFFSET,
      channels: NO_CHANNELS,
      channelStart: 0,
      line,
    });
    this.order.push({ kind: 'joint', index });
    this.pushOpen(index);
    this.newline();
  }

  private openEndSite(parent: number): void {
    // End Sites do not count towards maxDepth: a chain of maxDepth joints may end in one.
    const index = this.endSites.length;
    this.endSites.push({
      parent,
      offset: NO_OFFSET,
      name: this.joints[parent]!.name + '_End',
      line: this.line,
    });
    this.order.push({ kind: 'end', index });
    this.pushOpen(~index);
  }

  private closeNode(node: number, flags: number): void {
    if (!(flags & HAS_OFFSET)) this.fail('structure', `${this.describeNode(node)} has no OFFSET`);
    if (node >= 0 && !(flags & HAS_CHANNELS)) {
      this.fail('channels', `${this.describeNode(node)} has no CHANNELS line`);
    }
    this.depth--;
  }

  private pushOpen(node: number): void {
    if (this.depth === this.openNodes.length) {
      const nodes = new Int32Array(this.depth * 2);
      nodes.set(this.openNodes);
      this.openNodes = nodes;
      const flags = new Uint8Array(this.depth * 2);
      flags.set(this.openFlags);
      this.openFlags = flags;
    }
    this.openNodes[this.depth] = node;
    this.openFlags[this.depth] = 0;
    this.depth++;
  }

  private readChannels(joint: Writable<Joint>): void {
    const count = this.readCount('CHANNELS count', 'channels');
    const countAt = this.pos;
    if (count > 6) {
      this.fail('channels', `CHANNELS ${count}: a joint has at most 6 channels`, countAt - 1);
    }
    const text = this.text;
    const ids = this.channelScratch;
    let seen = 0;
    let listed = 0;
    let key = 0;
    for (;;) {
      this.skipInline();
      if (this.atLineEnd()) break;
      const a = this.pos;
      const first = text.charCodeAt(a);
      // A brace after the names (one-line blocks): leave it to the hierarchy loop.
      if (first === 123 || first === 125) break;
      const b = this.tokenEnd();
      listed++;
      if (listed <= 6) {
        const id = channelId(text, a, b);
        if (id < 0) {
          this.fail(
            'channels',
            `unknown channel ${quote(this.tokenText(a))} (expected Xposition … Zrotation)`,
            a,
          );
        }
        if (seen & (1 << id)) {
          this.fail('channels', `${CHANNEL_NAMES[id]} is listed twice`, a);
        }
        seen |= 1 << id;
        if (listed <= count) {
          ids[listed - 1] = id as ChannelId;
          key = key * 8 + id + 1;
        }
      }
      this.pos = b;
    }
    if (listed !== count) {
      this.fail(
        'channels',
        `CHANNELS says ${count} but lists ${listed} channel name${listed === 1 ? '' : 's'}`,
      );
    }
    let channels = this.channelLists.get(key);
    if (channels === undefined) {
      channels = ids.slice(0, count);
      this.channelLists.set(key, channels);
    }
    joint.channels = channels;
    joint.channelStart = this.channelCount;
    this.channelCount += count;
  }

  // ---------------------------------------------------------------------------------------------
  // MOTION

  private readMotion(): { frameCount: number; frameTime: number; data: Float64Array } {
    const text = this.text;
    // "Frames:" (also "Frames :" and any letter case).
    this.skipBlank();
    if (this.pos >= this.end) this.fail('eof', 'unexpected end of file: expected "Frames:"');
    let a = this.pos;
    let b = this.rawTokenEnd(a);
    if (this.is(a, b, 'FRAMES:')) {
      this.pos = b;
    } else if (this.is(a, b, 'FRAMES')) {
      this.pos = b;
      this.skipInline();
      if (text.charCodeAt(this.pos) !== 58) this.fail('syntax', 'expected ":" after Frames');
      this.pos++;
    } else if (this.is(a, a + 7, 'FRAMES:')) {
      this.pos = a + 7; // "Frames:534"
    } else {
      this.fail('syntax', `expected "Frames:", found ${quote(this.tokenText(a))}`);
    }
    const framesLine = this.line;
    const declared = this.readCount('Frames:', 'frames');
    const C = this.channelCount;
    if (C === 0) this.fail('channels', 'the skeleton has no channels: nothing to animate');
    // Refuse early only when the text could really hold that many values (≥ 2 characters each);
    // a header that merely lies is reported where its data ends.
    const maxValues = this.limits.maxValues;
    if (declared * C > maxValues && this.end - this.pos >= 2 * maxValues) {
      this.fail(
        'limit',
        `${declared} frames × ${C} channels is more than the ${this.limits.maxValues}-value limit`,
      );
    }
    this.endLine('Frames:');

    // "Frame Time:" (also "Frame Time :", "FrameTime:").
    this.skipBlank();
    if (this.pos >= this.end) this.fail('eof', 'unexpected end of file: expected "Frame Time:"');
    a = this.pos;
    b = this.rawTokenEnd(a);
    let ok = false;
    if (this.is(a, b, 'FRAMETIME:')) {
      this.pos = b;
      ok = true;
    } else if (this.is(a, b, 'FRAMETIME')) {
      this.pos = b;
      ok = true;
      this.skipInline();
      if (text.charCodeAt(this.pos) !== 58) ok = false;
      else this.pos++;
    } else if (this.is(a, b, 'FRAME')) {
      this.pos = b;
      this.skipInline();
      const ta = this.pos;
      const tb = this.rawTokenEnd(ta);
      if (this.is(ta, tb, 'TIME:')) {
        this.pos = tb;
        ok = true;
      } else if (this.is(ta, tb, 'TIME')) {
        this.pos = tb;
        this.skipInline();
        if (text.charCodeAt(this.pos) === 58) {
          this.pos++;
          ok = true;
        }
      } else if (this.is(ta, ta + 5, 'TIME:')) {
        this.pos = ta + 5;
        ok = true;
      }
    }
    if (!ok) this.fail('syntax', `expected "Frame Time:", found ${quote(this.tokenText(a))}`);
    const timeAt = this.pos;
    const frameTime = this.readNumber('Frame Time', 'frames');
    if (!(frameTime > 0)) {
      this.fail('frames', `Frame Time ${frameTime} s: must be above zero`, timeAt + 1);
    }
    if (frameTime < MIN_FRAME_TIME || frameTime > MAX_FRAME_TIME) {
      this.fail(
        'frames',
        `Frame Time ${frameTime} s is absurd (expected ${MIN_FRAME_TIME} to ${MAX_FRAME_TIME} s)`,
        timeAt + 1,
      );
    }
    this.endLine('Frame Time');
    const { frameCount, data } = this.readFrames(declared, framesLine);
    return { frameCount, frameTime, data };
  }

  /**
   * The frame rows: C values per non-blank line, straight into a growing Float64Array.
   * Rows beyond the declared count are kept (warning); once the declared count is met, the first
   * line that is not a valid row ends the data (warning). Before that, a bad row is an error.
   */
  private readFrames(
    declared: number,
    framesLine: number,
  ): { frameCount: number; data: Float64Array } {
    const text = this.text;
    const end = this.end;
    const C = this.channelCount;
    const maxValues = this.limits.maxValues;
    // F×C frame-major, i = f*C + c. Room for one row; after it, sized from that row's length.
    // (Never above maxValues: a row that does not fit is refused at the capacity check.)
    let capacity = Math.min(C, maxValues);
    let data = new Float64Array(capacity);
    let n = 0;
    let frames = 0;
    let p = this.pos;
    let line = this.line;
    let lineStart = this.lineStart;
    let nextProgress = p + PROGRESS_STEP;
    const pow10 = POW10;
    const onProgress = this.onProgress;
    let firstExtraLine = 0;
    let lastRowLine = 0;
    for (;;) {
      // At a line start.
      let c = text.charCodeAt(p);
      while (c === 32 || c === 9) c = text.charCodeAt(++p);
      if (c === 10 || c === 13) {
        p++;
        if (c === 13 && text.charCodeAt(p) === 10) p++;
        line++;
        lineStart = p;
        continue;
      }
      if (p >= end) break;
      if (p >= nextProgress && onProgress !== undefined) {
        onProgress(p / end);
        nextProgress = p + PROGRESS_STEP;
      }
      if (n + C > capacity) {
        if (n + C > maxValues) {
          this.sync(p, line, lineStart);
          this.fail('limit', `more than ${maxValues} frame values (frames × channels)`);
        }
        let next =
          frames === 1 ? estimateCapacity(end - p, p - this.pos, declared, C) : capacity * 2;
        next = Math.min(Math.max(next, n + C), maxValues);
        const grown = new Float64Array(next);
        grown.set(data.subarray(0, n));
        data = grown;
        capacity = next;
      }
      const rowStart = n;
      let k = 0;
      let bad = -1;
      for (;;) {
        if (k === C) {
          bad = p;
          break;
        }
        // Inlined copy of scanNumber (number.ts) for speed; same grammar, same exactness.
        const start = p;
        c = text.charCodeAt(p);
        let negative = false;
        if (c === 45) {
          negative = true;
          c = text.charCodeAt(++p);
        } else if (c === 43) {
          c = text.charCodeAt(++p);
        }
        // Up to 15 digits the mantissa is an exact integer double.
        let mantissa = 0;
        const digitsStart = p;
        while (c >= 48 && c <= 57) {
          mantissa = mantissa * 10 + (c - 48);
          c = text.charCodeAt(++p);
        }
        let digits = p - digitsStart;
        let scale = 0;
        if (c === 46) {
          const fractionStart = ++p;
          c = text.charCodeAt(p);
          while (c >= 48 && c <= 57) {
            mantissa = mantissa * 10 + (c - 48);
            c = text.charCodeAt(++p);
          }
          scale = p - fractionStart;
          digits += scale;
        }
        let v: number;
        if (
          digits > 0 &&
          digits <= 15 &&
          (c === 32 || c === 9 || c === 10 || c === 13 || c !== c)
        ) {
          // Signed before dividing (the same double: rounding is symmetric): before this loop is
          // optimized, every double it makes is a heap object, and this makes one, not two.
          v = (negative ? -mantissa : mantissa) / pow10[scale]!;
        } else {
          // Exponents, long mantissas and bad tokens: the general scanner decides.
          const q = scanNumber(text, start);
          v = scanned[0]!;
          if (q < 0 || v - v !== 0) {
            bad = start;
            break;
          }
          p = q;
          c = text.charCodeAt(p);
        }
        data[n++] = v;
        k++;
        while (c === 32 || c === 9) c = text.charCodeAt(++p);
        if (c === 10 || c === 13 || c !== c) break;
      }
      if (bad < 0 && k === C) {
        frames++;
        lastRowLine = line;
        if (frames > declared && firstExtraLine === 0) firstExtraLine = line;
        continue; // p is at the line break (or the end), handled at the loop top
      }
      // A bad row.
      n = rowStart;
      this.sync(p, line, lineStart);
      if (frames >= declared) {
        this.warn(line, 'text after the last frame ignored (from here to the end of the file)');
        p = end;
        break;
      }
      if (bad >= 0 && k < C) {
        const b = this.rawTokenEnd(bad);
        const reason = `value ${k + 1} of ${C}: ${describeBadNumber(this.tokenText(bad, b))}`;
        this.fail('number', reason, bad, k);
      }
      // Wrong count: count the whole row for the message.
      const total = k + (bad >= 0 ? this.countTokens(bad) : 0);
      this.fail(
        'frames',
        `${total} value${total === 1 ? '' : 's'}, expected ${C}`,
        bad >= 0 ? bad : p,
        bad >= 0 ? C : k,
      );
    }
    this.sync(p, line, lineStart);
    if (frames < declared) {
      const where =
        frames === 0
          ? 'there are no frame rows'
          : `the data ends after ${frames} frame${frames === 1 ? '' : 's'} (last row on line ${lastRowLine})`;
      this.fail('frames', `Frames: ${declared} on line ${framesLine}, but ${where}`);
    }
    if (frames > declared) {
      this.warn(
        firstExtraLine,
        `${frames - declared} more frame row${frames - declared === 1 ? '' : 's'} than the declared Frames: ${declared}; kept`,
      );
    }
    if (n !== capacity) data = data.slice(0, n);
    return { frameCount: frames, data };
  }

  private sync(p: number, line: number, lineStart: number): void {
    this.pos = p;
    this.line = line;
    this.lineStart = lineStart;
  }

  /** Blank-separated tokens from `p` to the end of its line. */
  private countTokens(p: number): number {
    const text = this.text;
    let count = 0;
    let c = text.charCodeAt(p);
    for (;;) {
      while (c === 32 || c === 9) c = text.charCodeAt(++p);
      if (c === 10 || c === 13 || c !== c) return count;
      count++;
      while (!(c === 32 || c === 9 || c === 10 || c === 13 || c !== c)) c = text.charCodeAt(++p);
    }
  }

  // ---------------------------------------------------------------------------------------------

  private buildSkeleton(): Skeleton {
    this.warnDuplicateNames();
    this.warnings.sort((x, y) => x.line - y.line);
    return {
      joints: this.joints,
      endSites: this.endSites,
      order: this.order,
      channelCount: this.channelCount,
    };
  }

  /** Warns about each named joint whose name an earlier joint already has. */
  private warnDuplicateNames(): void {
    const joints = this.joints;
    // Joint indices sorted by name, equal names in file order (the sort is stable): 4 bytes a
    // joint, where a Map of the names cost ~90 and its growth triggered a GC at the peak.
    const byName = new Int32Array(joints.length);
    for (let i = 0; i < byName.length; i++) byName[i] = i;
    byName.sort((x, y) => {
      const a = joints[x]!.name;
      const b = joints[y]!.name;
      return a < b ? -1 : a > b ? 1 : 0;
    });
    let first = joints[byName[0]!]!;
    for (let k = 1; k < byName.length; k++) {
      const j = joints[byName[k]!]!;
      if (j.name !== first.name) {
        first = j;
      } else if (j.name.length > 0) {
        this.warn(j.line, `joint name ${quoteName(j.name)} is also used on line ${first.line}`);
      }
    }
  }
}

/** A joint name for messages: quoted, at most 40 characters. */
function quoteName(name: string): string {
  return quote(name.length > 40 ? name.slice(0, 39) + '…' : name);
}

// Hierarchy keywords, told apart once per token by hierarchyKeyword.
const NOT_A_KEYWORD = 0;
const ROOT = 1;
const JOINT = 2;
/** "End" (followed by "Site") or "EndSite". */
const END_SITE = 3;
const OFFSET = 4;
const CHANNELS = 5;
const MOTION = 6;

/** Which hierarchy keyword text[a, b) is, in any letter case. */
function hierarchyKeyword(text: string, a: number, b: number): number {
  switch (b - a) {
    case 3:
      return isKeyword(text, a, b, 'END') ? END_SITE : NOT_A_KEYWORD;
    case 4:
      return isKeyword(text, a, b, 'ROOT') ? ROOT : NOT_A_KEYWORD;
    case 5:
      return isKeyword(text, a, b, 'JOINT') ? JOINT : NOT_A_KEYWORD;
    case 6:
      if (isKeyword(text, a, b, 'OFFSET')) return OFFSET;
      return isKeyword(text, a, b, 'MOTION') ? MOTION : NOT_A_KEYWORD;
    case 7:
      return isKeyword(text, a, b, 'ENDSITE') ? END_SITE : NOT_A_KEYWORD;
    case 8:
      return isKeyword(text, a, b, 'CHANNELS') ? CHANNELS : NOT_A_KEYWORD;
    default:
      return NOT_A_KEYWORD;
  }
}

/** Case-insensitive comparison of text[a, b) with an upper-case ASCII keyword. */
function isKeyword(text: string, a: number, b: number, keyword: string): boolean {
  if (b - a !== keyword.length) return false;
  for (let i = 0; i < keyword.length; i++) {
    let c = text.charCodeAt(a + i);
    if (c >= 97 && c <= 122) c -= 32;
    if (c !== keyword.charCodeAt(i)) return false;
  }
  return true;
}

/** Channel id of text[a, b), case-insensitive, or -1. Compares in place: no string per name. */
function channelId(text: string, a: number, b: number): number {
  if (b - a !== 9) return -1;
  const axis = text.charCodeAt(a) | 32;
  if (axis < 120 || axis > 122) return -1; // x, y, z
  if (isKeyword(text, a + 1, b, 'POSITION')) return axis - 120;
  if (isKeyword(text, a + 1, b, 'ROTATION')) return axis - 120 + 3;
  return -1;
}

/**
 * Capacity (values) after the first row: the rows the rest of the text can hold at the first
 * row's length, a little over, but never more than the declared count unless the text says so.
 */
function estimateCapacity(
  remaining: number,
  firstRowLength: number,
  declared: number,
  C: number,
): number {
  const byText = Math.ceil((remaining / Math.max(1, firstRowLength)) * 1.05) + 2;
  return Math.max(2, declared > 0 ? Math.min(declared, byText) : byText) * C;
}

function formatSize(chars: number): string {
  return chars >= 1024 * 1024 ? `${(chars / (1024 * 1024)).toFixed(1)} MB` : `${chars} bytes`;
}
