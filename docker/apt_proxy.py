#!/usr/bin/python3
"""A small forward HTTP proxy for `docker build`'s apt steps when the engine runs in a network
namespace of its own (scripts/test_containers.sh): that namespace has no route out, so the
build containers reach the package mirror through this proxy instead of through a bridge, NAT
or forwarding in the machine's root namespace.

Two halves joined by a Unix socket (a path in the file system reaches across namespaces):
  serve  runs in the root namespace, listens on the socket and forwards each request to its
         host, but only to the hosts named with --allow (the machine's apt sources);
  relay  runs inside the engine's namespace, listens on a TCP address the build containers
         can reach (the bridge's gateway) and copies bytes to and from the socket.

Usage: apt_proxy.py serve --socket PATH --allow HOST [--allow HOST ...]
       apt_proxy.py relay --socket PATH --listen ADDRESS:PORT"""

import argparse
import os
import socket
import sys
import threading
from urllib.parse import urlsplit

HEAD_LIMIT_BYTES = 65536


def pipe(source, sink):
    """Copies bytes until either side closes, then closes both."""
    try:
        while True:
            data = source.recv(65536)
            if not data:
                break
            sink.sendall(data)
    except OSError:
        pass
    finally:
        for s in (source, sink):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass


def join(a, b):
    threading.Thread(target=pipe, args=(b, a), daemon=True).start()
    pipe(a, b)
    a.close()
    b.close()


def read_head(client):
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = client.recv(4096)
        if not chunk or len(data) > HEAD_LIMIT_BYTES:
            return None
        data += chunk
    return data


def refuse(client, status):
    client.sendall(f"HTTP/1.1 {status}\r\nConnection: close\r\nContent-Length: 0\r\n\r\n"
                   .encode())
    client.close()


def serve_one(client, allowed):
    head = read_head(client)
    if head is None:
        client.close()
        return
    line, _, rest = head.partition(b"\r\n")
    try:
        method, target, version = line.decode("ascii").split(" ")
    except ValueError:
        return refuse(client, "400 Bad Request")
    if method == "CONNECT":
        host, _, port = target.rpartition(":")
        port = int(port or 443)
        forward = b""
    else:
        url = urlsplit(target)
        if url.scheme != "http" or not url.hostname:
            return refuse(client, "400 Bad Request")
        host, port = url.hostname, url.port or 80
        path = url.path + (f"?{url.query}" if url.query else "")
        forward = f"{method} {path or '/'} {version}\r\n".encode() + rest
    if host not in allowed:
        print(f"apt_proxy: refused {host} (not in the apt sources)", file=sys.stderr)
        return refuse(client, "403 Forbidden")
    try:
        upstream = socket.create_connection((host, port), timeout=30)
        upstream.settimeout(None)
    except OSError:
        return refuse(client, "502 Bad Gateway")
    if method == "CONNECT":
        client.sendall(b"HTTP/1.1 200 Connection established\r\n\r\n")
    else:
        upstream.sendall(forward)
    join(client, upstream)


def serve(args):
    if os.path.exists(args.socket):
        os.unlink(args.socket)
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(args.socket)
    os.chmod(args.socket, 0o600)
    listener.listen(64)
    allowed = set(args.allow)
    while True:
        client, _ = listener.accept()
        threading.Thread(target=serve_one, args=(client, allowed), daemon=True).start()


def relay_one(client, path):
    upstream = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        upstream.connect(path)
    except OSError:
        client.close()
        return
    join(client, upstream)


def relay(args):
    address, _, port = args.listen.rpartition(":")
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    listener.bind((address, int(port)))
    listener.listen(64)
    while True:
        client, _ = listener.accept()
        threading.Thread(target=relay_one, args=(client, args.socket), daemon=True).start()


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="mode", required=True)
    s = sub.add_parser("serve")
    s.add_argument("--socket", required=True)
    s.add_argument("--allow", action="append", required=True, help="a host apt may reach")
    r = sub.add_parser("relay")
    r.add_argument("--socket", required=True)
    r.add_argument("--listen", required=True, help="ADDRESS:PORT inside the namespace")
    args = p.parse_args()
    (serve if args.mode == "serve" else relay)(args)


if __name__ == "__main__":
    main()
