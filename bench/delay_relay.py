"""A TCP relay that delays every byte by D ms in each direction (one-way latency, no loss,
no bandwidth limit): the stand-in for `tc netem delay` on kernels without sch_netem.

    python3 bench/delay_relay.py LISTEN_HOST LISTEN_PORT TARGET_HOST TARGET_PORT DELAY_MS
"""
import asyncio
import socket
import sys


async def pipe(reader, writer, delay):
    loop = asyncio.get_running_loop()
    queue = asyncio.Queue()

    async def read():
        while True:
            data = await reader.read(65536)
            await queue.put((loop.time() + delay, data))
            if not data:
                return

    async def write():
        while True:
            due, data = await queue.get()
            wait = due - loop.time()
            if wait > 0:
                await asyncio.sleep(wait)
            if not data:
                writer.close()
                return
            writer.write(data)
            await writer.drain()

    try:
        await asyncio.gather(read(), write())
    except (ConnectionError, OSError):
        writer.close()


async def main():
    lhost, lport, thost, tport, delay_ms = sys.argv[1:6]
    delay = float(delay_ms) / 1000.0

    async def serve(r1, w1):
        try:
            r2, w2 = await asyncio.open_connection(thost, int(tport))
        except OSError:
            # The server is not listening yet: the client retries.
            w1.close()
            return
        for w in (w1, w2):
            w.get_extra_info("socket").setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        await asyncio.gather(pipe(r1, w2, delay), pipe(r2, w1, delay))

    server = await asyncio.start_server(serve, lhost, int(lport))
    async with server:
        await server.serve_forever()


asyncio.run(main())
