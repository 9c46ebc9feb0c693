import { defineConfig } from '@playwright/test';
import base from './playwright.config';

/** The browser benchmark (`npm run bench:browser`): not part of the e2e suite. */
export default defineConfig({
  ...base,
  testMatch: /bench\..*\.ts$/,
  timeout: 180_000,
  reporter: [['list']],
});
