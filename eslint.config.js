import js from '@eslint/js';
import tseslint from 'typescript-eslint';
import globals from 'globals';

// DOM and browser globals that the pure core must never touch (design §4).
const browserOnlyGlobals = Object.keys(globals.browser).filter(
  (name) =>
    !(name in globals.es2021) &&
    ![
      'console',
      'performance',
      'TextDecoder',
      'TextEncoder',
      'URL',
      'queueMicrotask',
      'setTimeout',
      'clearTimeout',
      'structuredClone',
      'crypto',
      'atob',
      'btoa',
    ].includes(name),
);

export default tseslint.config(
  {
    ignores: [
      'dist/**',
      'bench/out/**',
      'node_modules/**',
      'test-results/**',
      'playwright-report/**',
      '.ci-out/**',
      'public/**',
    ],
  },
  js.configs.recommended,
  ...tseslint.configs.recommended,
  {
    languageOptions: { globals: { ...globals.node, ...globals.browser } },
    rules: {
      '@typescript-eslint/no-unused-vars': [
        'error',
        { argsIgnorePattern: '^_', varsIgnorePattern: '^_' },
      ],
      'no-eval': 'error',
      'no-implied-eval': 'error',
      'no-new-func': 'error',
    },
  },
  {
    files: ['src/core/**/*.ts'],
    languageOptions: { globals: { ...globals.es2021 } },
    rules: {
      'no-restricted-imports': [
        'error',
        {
          patterns: [
            { group: ['three', 'three/*'], message: 'src/core is pure: no three.js.' },
            { group: ['zustand', 'zustand/*'], message: 'src/core is pure: no store.' },
            { group: ['**/app/**', '**/app'], message: 'src/core may not import src/app.' },
            { group: ['node:*'], message: 'src/core runs in the browser too: no Node modules.' },
          ],
          // Exact names only: a pattern 'path' would also match our own src/core/path imports.
          paths: ['fs', 'path', 'os', 'crypto', 'child_process'].map((name) => ({
            name,
            message: 'src/core runs in the browser too: no Node modules.',
          })),
        },
      ],
      'no-restricted-globals': [
        'error',
        ...browserOnlyGlobals.map((name) => ({
          name,
          message: 'src/core is pure: no DOM globals.',
        })),
      ],
    },
  },
);
