/** Turning anything thrown (here or in the worker) into one line of text for the status bar. */

/** A BvhError-like value: `line` and `reason` (also after crossing the worker boundary). */
interface Located {
  readonly line: number;
  readonly reason: string;
  readonly excerpt?: unknown;
}

function isLocated(value: unknown): value is Located {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as { line?: unknown; reason?: unknown };
  return typeof v.line === 'number' && typeof v.reason === 'string';
}

/** Longest message shown (status lines are one line). */
const MAX_MESSAGE = 300;

export function describeError(error: unknown): string {
  let text: string;
  if (isLocated(error)) {
    text = `line ${error.line}: ${error.reason}`;
    // The parser quotes ≤ 60 characters of the offending line (issue 6 rule 1).
    const excerpt = typeof error.excerpt === 'string' ? error.excerpt.trim() : '';
    if (excerpt !== '' && !error.reason.includes(excerpt))
      text += ` (near "${excerpt.slice(0, 60)}")`;
  } else if (error instanceof Error) text = error.message;
  else if (
    typeof error === 'object' &&
    error !== null &&
    typeof (error as { message?: unknown }).message === 'string'
  ) {
    text = (error as { message: string }).message;
  } else text = String(error);
  text = text.replace(/\s+/g, ' ').trim();
  if (text === '') text = 'unknown error';
  return text.length > MAX_MESSAGE ? `${text.slice(0, MAX_MESSAGE - 1)}…` : text;
}
