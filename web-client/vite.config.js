import { defineConfig } from 'vite';

// Relative asset URLs, so the daemon can serve dist/ at / (or behind a reverse-proxy prefix).
export default defineConfig({
  base: './',
  build: { outDir: 'dist', emptyOutDir: true, sourcemap: false, chunkSizeWarningLimit: 1200 },
  // npm run dev: open http://localhost:5173/?ws=ws://127.0.0.1:8090/ with the mock server running
  server: { port: 5173, strictPort: false },
});
