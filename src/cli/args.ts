/** Minimal argv parsing for the CLI: positionals, `--flag`, `--key value`, repeatable keys. */

export class UsageError extends Error {
  override name = 'UsageError';
}

export interface ParsedArgs {
  readonly positionals: string[];
  readonly flags: Set<string>;
  readonly values: Map<string, string[]>;
}

/** `valued` lists the options that take a value; any other `--x` is a boolean flag. */
export function parseArgs(
  argv: readonly string[],
  valued: readonly string[],
  known: readonly string[],
): ParsedArgs {
  const positionals: string[] = [];
  const flags = new Set<string>();
  const values = new Map<string, string[]>();
  for (let i = 0; i < argv.length; i++) {
    const arg = argv[i];
    if (!arg.startsWith('--')) {
      positionals.push(arg);
      continue;
    }
    const eq = arg.indexOf('=');
    const key = eq > 0 ? arg.slice(2, eq) : arg.slice(2);
    if (!valued.includes(key) && !known.includes(key))
      throw new UsageError(`unknown option --${key}`);
    if (valued.includes(key)) {
      const value = eq > 0 ? arg.slice(eq + 1) : argv[++i];
      if (value === undefined) throw new UsageError(`--${key} needs a value`);
      const list = values.get(key) ?? [];
      list.push(value);
      values.set(key, list);
    } else {
      flags.add(key);
    }
  }
  return { positionals, flags, values };
}

export function single(args: ParsedArgs, key: string): string | undefined {
  const list = args.values.get(key);
  if (!list) return undefined;
  if (list.length > 1) throw new UsageError(`--${key} given more than once`);
  return list[0];
}

/** A finite number from the command line, or a UsageError naming the option. */
export function numberArg(text: string, what: string): number {
  const value = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(text.trim()) ? Number(text) : NaN;
  if (!Number.isFinite(value)) throw new UsageError(`${what}: "${text}" is not a number`);
  return value;
}

export function integerArg(text: string, what: string, min: number, max: number): number {
  const value = numberArg(text, what);
  if (!Number.isInteger(value) || value < min || value > max)
    throw new UsageError(`${what}: ${text} is not an integer in [${min}, ${max}]`);
  return value;
}
