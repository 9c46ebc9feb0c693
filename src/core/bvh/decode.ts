/**
 * Bytes → text for `parseBvh`, for the app and the CLI: UTF-8 (BOM dropped), UTF-16 LE/BE with a
 * BOM transcoded, and bytes that are not valid UTF-8 read as Windows-1252 (old exporters) with a
 * warning, so a name like "Bíceps" is not turned into U+FFFD silently.
 */
export interface DecodedBvh {
  readonly text: string;
  /** 'utf-8' | 'utf-16le' | 'utf-16be' | 'windows-1252' */
  readonly encoding: string;
  readonly warnings: string[];
}

export function decodeBvhBytes(bytes: Uint8Array): DecodedBvh {
  const b0 = bytes[0];
  const b1 = bytes[1];
  if (b0 === 0xff && b1 === 0xfe) {
    return transcoded(new TextDecoder('utf-16le').decode(bytes.subarray(2)), 'utf-16le');
  }
  if (b0 === 0xfe && b1 === 0xff) {
    return transcoded(new TextDecoder('utf-16be').decode(bytes.subarray(2)), 'utf-16be');
  }
  const start = b0 === 0xef && b1 === 0xbb && bytes[2] === 0xbf ? 3 : 0;
  const body = bytes.subarray(start);
  try {
    return {
      text: new TextDecoder('utf-8', { fatal: true }).decode(body),
      encoding: 'utf-8',
      warnings: [],
    };
  } catch {
    return {
      text: new TextDecoder('windows-1252').decode(body),
      encoding: 'windows-1252',
      warnings: ['the file is not valid UTF-8: read as Windows-1252 (check non-ASCII names)'],
    };
  }
}

function transcoded(text: string, encoding: string): DecodedBvh {
  return { text, encoding, warnings: [`the file is ${encoding.toUpperCase()}: read it as such`] };
}
