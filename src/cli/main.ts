/**
 * Footpath CLI (design §6): `info`, `positions`, `edit`. User errors go to stderr as one line
 * and exit with code 2; never a stack trace for bad input.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { basename } from 'node:path';
import { BvhError } from '../core/bvh/errors';
import { parseBvh } from '../core/bvh/parse';
import { DocError } from '../core/doc/errors';
import { UsageError } from './args';
import { runEdit } from './edit';
import { runInfo } from './info';
import { runPositions } from './positions';
import { runTravel } from './travel';
import type { Motion } from '../core/motion/types';
import type { BvhWarning } from '../core/bvh/errors';

const USAGE = `usage: footpath <command> ...
  info <clip.bvh> [--json]
  positions <clip.bvh> [--frames A:B] [--json|--csv]
  edit <clip.bvh> (--edits edit.json | --move I:DX,DZ ...) [--method footpath|paper|naive]
       [--controls N|auto] --out out.bvh [--report report.json]
  travel <clip.bvh> [--loops K] --out out.bvh   (in-place motion walked on a still floor)`;

/** What a command writes; main() decides where it goes, so tests can call commands directly. */
export interface Io {
  out(text: string): void;
  err(text: string): void;
  readText(path: string): string;
  writeText(path: string, text: string): void;
}

const nodeIo: Io = {
  out: (text) => process.stdout.write(text),
  err: (text) => process.stderr.write(text),
  readText: (path) => readFileSync(path, 'utf8'),
  writeText: (path, text) => writeFileSync(path, text),
};

export interface LoadedClip {
  readonly path: string;
  readonly motion: Motion;
  readonly warnings: readonly BvhWarning[];
}

/** Reads and parses a clip; a BvhError is re-thrown as a ClipError naming the file. */
export function loadClip(io: Io, path: string): LoadedClip {
  let text: string;
  try {
    text = io.readText(path);
  } catch (error) {
    throw new ClipError(
      `${path}: cannot read file (${(error as NodeJS.ErrnoException).code ?? String(error)})`,
    );
  }
  try {
    const { motion, warnings } = parseBvh(text);
    return { path, motion, warnings };
  } catch (error) {
    if (error instanceof BvhError) throw new ClipError(`${basename(path)}: ${error.message}`);
    throw error;
  }
}

export class ClipError extends Error {
  override name = 'ClipError';
}

export async function main(argv: readonly string[], io: Io = nodeIo): Promise<number> {
  const [command, ...rest] = argv;
  try {
    switch (command) {
      case 'info':
        runInfo(rest, io);
        return 0;
      case 'positions':
        runPositions(rest, io);
        return 0;
      case 'edit':
        runEdit(rest, io);
        return 0;
      case 'travel':
        runTravel(rest, io);
        return 0;
      case undefined:
      case '--help':
      case 'help':
        io.out(USAGE + '\n');
        return command === undefined ? 2 : 0;
      default:
        throw new UsageError(`unknown command "${command}"`);
    }
  } catch (error) {
    if (error instanceof UsageError) {
      io.err(`footpath: ${error.message}\n${USAGE}\n`);
      return 2;
    }
    if (error instanceof ClipError || error instanceof DocError) {
      io.err(`footpath: ${error.message}\n`);
      return 2;
    }
    throw error;
  }
}

// Run when executed directly (`tsx src/cli/main.ts ...`), not when imported by tests or bin/.
if (process.argv[1] && /src[\\/]cli[\\/]main\.ts$/.test(process.argv[1])) {
  main(process.argv.slice(2)).then(
    (code) => (process.exitCode = code),
    (error: unknown) => {
      process.stderr.write(
        `footpath: internal error: ${error instanceof Error ? error.message : String(error)}\n`,
      );
      process.exitCode = 1;
    },
  );
}
