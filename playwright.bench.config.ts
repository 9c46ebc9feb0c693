import { defineConfig } from '@playwright/test';
import base from './playwright.config';

/**
 * The browser benchmark (`npm run bench:browser`) and the README screenshot
 * (`npm run docs:screenshot`): not part of the e2e suite.
 */
export default defineConfig({
  ...base,
  testMatch: /(bench|docs)\..*\.ts$/,
  timeout: 180_000,
  reporter: [['list']],
});
