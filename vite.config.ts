import { defineConfig } from 'vitest/config';

export default defineConfig({
  base: './',
  server: { host: '127.0.0.1', port: 5173, strictPort: true },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true },
  build: { chunkSizeWarningLimit: 1200, sourcemap: true },
  worker: { format: 'es' },
  test: {
    environment: 'node',
    include: ['tests/**/*.test.ts'],
    testTimeout: 30_000,
    // .ci/run reads the JSON report to print its closing `tests: N passed, N failed` line.
    reporters: process.env.FOOTPATH_UNIT_JSON ? ['default', 'json'] : ['default'],
    outputFile: process.env.FOOTPATH_UNIT_JSON
      ? { json: process.env.FOOTPATH_UNIT_JSON }
      : undefined,
  },
});
