"""A meshcat server that listens on one address only.

meshcat 0.3.2's server binds its ZeroMQ socket to the host it is given but its web server
(tornado ``Application.listen(port)``) to every interface. ``python -m
experiments.scenes.server --host 127.0.0.1`` runs the same bridge with the web server bound to
``--host`` too, and prints ``zmq_url=...`` and ``web_url=...`` as meshcat's server does
(:func:`experiments.scenes.common.start_server` reads them).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

__all__ = ["main"]


def _bridge(host: str) -> Any:
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class Bridge(ZMQWebSocketBridge):
        def make_app(self):  # noqa: ANN202 - tornado Application
            app = super().make_app()
            listen = app.listen
            app.listen = lambda port, **kw: listen(port, address=self.host, **kw)
            return app

    return Bridge(host=host)


def main(argv: Sequence[str] | None = None) -> int:
    """Serve until killed."""
    ap = argparse.ArgumentParser(prog="python -m experiments.scenes.server")
    ap.add_argument("--host", default="127.0.0.1", help="address to listen on")
    args = ap.parse_args(argv)
    bridge = _bridge(args.host)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
