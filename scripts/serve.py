#!/usr/bin/env python3
"""Serves a folder on 127.0.0.1 with the right MIME type for .wasm and no caching.

A .wasm with a precompressed FILE.gz beside it (scripts/web.sh writes them) is
sent gzipped to a browser that accepts gzip, as any static host would send it,
so the bytes the page downloads are the bytes a visitor downloads.

Usage: scripts/serve.py [--port N] DIR
"""
import argparse
import functools
import http.server
import os


class Handler(http.server.SimpleHTTPRequestHandler):
    extensions_map = {
        **http.server.SimpleHTTPRequestHandler.extensions_map,
        ".wasm": "application/wasm",
        ".js": "text/javascript",
    }

    def send_head(self):
        path = self.translate_path(self.path)
        gz = path + ".gz"
        if path.endswith(".wasm") and os.path.isfile(gz) and "gzip" in self.headers.get("Accept-Encoding", ""):
            f = open(gz, "rb")
            self.send_response(200)
            self.send_header("Content-Type", "application/wasm")
            self.send_header("Content-Encoding", "gzip")
            self.send_header("Content-Length", str(os.fstat(f.fileno()).st_size))
            self.end_headers()
            return f
        return super().send_head()

    def end_headers(self):
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def log_message(self, fmt, *args):
        pass


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--port", type=int, default=8080)
    parser.add_argument("dir")
    args = parser.parse_args()
    handler = functools.partial(Handler, directory=args.dir)
    with http.server.ThreadingHTTPServer(("127.0.0.1", args.port), handler) as server:
        server.serve_forever()


if __name__ == "__main__":
    main()
