import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { decodeBvhBytes, parseBvh } from '../../../../src/core/bvh';

const FIXTURES = path.resolve(__dirname, '../../../fixtures/bvh');
const bytes = (file: string) => new Uint8Array(readFileSync(path.join(FIXTURES, file)));
const basic = readFileSync(path.join(FIXTURES, 'ok_basic.bvh'), 'utf8');

describe('decodeBvhBytes', () => {
  it('transcodes UTF-16 LE and BE files that carry a BOM, with a warning', () => {
    for (const [file, encoding] of [
      ['err_utf16le_bom.bvh', 'utf-16le'],
      ['err_utf16be_bom.bvh', 'utf-16be'],
    ] as const) {
      const decoded = decodeBvhBytes(bytes(file));
      expect(decoded.encoding).toBe(encoding);
      expect(decoded.text).toBe(basic);
      expect(decoded.warnings.length).toBe(1);
      expect(parseBvh(decoded.text).motion.frameCount).toBe(2);
    }
  });

  it('drops a UTF-8 BOM and keeps UTF-8 names', () => {
    const decoded = decodeBvhBytes(bytes('ok_bom.bvh'));
    expect(decoded).toEqual({ text: basic, encoding: 'utf-8', warnings: [] });
    const names = decodeBvhBytes(bytes('ok_names_unicode.bvh'));
    expect(parseBvh(names.text).motion.skeleton.joints[0]!.name).toBe('Bíceps_日本');
  });

  it('reads bytes that are not UTF-8 as Windows-1252, with a warning', () => {
    const latin = new Uint8Array(readFileSync(path.join(FIXTURES, 'ok_basic.bvh')));
    const text = Buffer.from(latin).toString('latin1').replace('ROOT Hips', 'ROOT B\u00edceps');
    const decoded = decodeBvhBytes(new Uint8Array(Buffer.from(text, 'latin1')));
    expect(decoded.encoding).toBe('windows-1252');
    expect(decoded.warnings[0]).toContain('not valid UTF-8');
    expect(parseBvh(decoded.text).motion.skeleton.joints[0]!.name).toBe('Bíceps');
  });
});
