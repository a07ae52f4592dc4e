// The viewer's build: one static page for hoi-serverd to serve at `/` (README "Viewer").
// `npm run build -- --outDir DIR` writes it to DIR (CMake puts it in build/<preset>/server/web,
// next to hoi-serverd, where the daemon looks by default). The .proto schema is imported as
// text from proto/hoi/v1/stream.proto at build time: one schema for C++, Python and the browser.
import { defineConfig } from 'vite';

export default defineConfig({
  base: '/',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    chunkSizeWarningLimit: 1024,
    reportCompressedSize: false,
  },
});
