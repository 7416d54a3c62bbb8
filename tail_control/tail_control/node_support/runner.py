"""Run one node or several composed nodes on one executor, with a clean stop on SIGINT and SIGTERM.

:func:`run` is the whole ``main()`` of every node executable::

    def main(args=None):
        return run([InnerLoop], args)

and :func:`run` with several classes is composition: every node in one
process on one executor (``executor`` = ``single``, ``multi`` or ``events``:
rclpy's ``SingleThreadedExecutor``, ``MultiThreadedExecutor`` and
``rclpy.experimental.EventsExecutor``; ``node``: the first node's ``preferred_executor``
attribute, so a parameter can choose).

A node executable made by :func:`main_for` without an explicit executor spins on its node's
``preferred_executor`` (the ``EventsExecutor`` when it names none), or on the one named by the
environment variable ``TAIL_EXECUTOR`` (``single``, ``multi``, ``events``; for comparisons such as
the ``graph`` benchmark).  Why
events: the SingleThreadedExecutor rebuilds its wait set in Python on every ``spin_once``
(every entity of the node: parameter and lifecycle services, timers, events), which cost
about 480 us of CPU per message round trip between two processes against 127 us on the
EventsExecutor (``/clock`` ping-pong, load 23), and a lockstep USRT run 13.1 s of CPU in the
estimator, outer and inner loops and the recorder against 4.8 s (1100 control steps).  The
EventsExecutor serves what these nodes use: subscriptions, timers (on the node's clock, also
simulated), services (lifecycle ``change_state``, ``~/enable``) and QoS event callbacks
(the inner loop's missed deadline).

Order of events:

1. ``rclpy.init`` without rclpy's own signal handlers; SIGINT and SIGTERM set
   a stop flag instead, so the context stays valid while the nodes shut down
   (rclpy's handlers would shut the context first, and a safe command could no
   longer be published).
2. Every node is constructed; a :class:`tail_dynamics.params.ParameterError`
   (bad parameter, from the file or the defaults) is logged as one fatal line
   naming the parameter, and ``run`` returns 2.
3. Lifecycle nodes whose ``autostart`` parameter is true are configured and
   activated here; the others wait for ``<node>/change_state`` (see
   :mod:`.lifecycle` and ``lifecycle_bringup``).
4. The executor spins until the stop flag is set, the context is shut down,
   or a callback raises (logged with its traceback, exit code 1); after a stop
   request it goes on for the longest ``drain_on_stop`` [s] of the nodes, or until
   the nodes that count their messages received none for ``DRAIN_QUIET`` (the
   recorder: messages already on their way still get written).
5. ``finally``: every lifecycle node still active is deactivated (its
   ``on_deactivate`` puts out the safe command) and shut down; a plain node's
   ``safe_stop()`` runs if it has one; every publisher waits (up to ``ACK_TIMEOUT``)
   until its reliable readers acknowledged what it sent; then ``executor.shutdown()``,
   ``destroy_node()`` for each node, ``rclpy.try_shutdown()``.
6. A stop whose drain or whose step 5 has not ended ``STOP_GRACE`` [s] (plus the longest
   ``drain_on_stop``) after it began ends the process: every thread's traceback goes to stderr
   (the node's log) and the exit code is 1 (:mod:`faulthandler`, a watchdog below the interpreter,
   so a thread stuck in C code holding the GIL cannot stop it).  No node outlives its launcher
   stuck in its own shutdown (seen once in fresh-clone CI: a node that had not ended 240 s after it
   and its peers got SIGTERM together, its launcher killed).  The deadline stays armed after
   :func:`run` returns (it is a process's whole ``main``): the interpreter's exit, where the
   executor and the DDS participant are destroyed, has to end within it too.

At any time ``SIGUSR1`` writes every thread's traceback to stderr and the node goes on
(:func:`faulthandler.register`, answered below the interpreter too, so it shows a main thread
blocked in C code that a Python signal handler would never reach); the launcher sends it to a
node that has not ended ``STOP_WAIT`` after its SIGTERM before it kills it.

Exit codes: 0 after a signal or a requested stop (:func:`request_stop`), 1
after an exception or a stop past its deadline, 2 after a parameter error.
"""
from __future__ import annotations

import faulthandler
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.executors import (
    ExternalShutdownException,
    MultiThreadedExecutor,
    SingleThreadedExecutor,
)
from rclpy.lifecycle import LifecycleNode
from rclpy.signals import SignalHandlerOptions
from tail_dynamics.params import ParameterError

from .heap import freeze_long_lived
from .lifecycle import BringupError, bring_down, bring_up

EXIT_OK, EXIT_ERROR, EXIT_PARAMETER = 0, 1, 2
ACK_TIMEOUT = 1.0   # s a stopping node waits for reliable readers to acknowledge its last messages

_stop = threading.Event()


_executor = []   # the running executor, woken on a stop request (the EventsExecutor's spin_once may not time out)


def request_stop() -> None:
    """Ask the running :func:`run` loop to stop cleanly (thread- and signal-safe)."""
    _stop.set()
    for ex in _executor:
        wake = getattr(ex, "wake", None)
        if wake is not None:
            wake()


def stop_spinning(executor, thread: threading.Thread, nodes, context=None, timeout: float = 5.0) -> None:
    """End an executor that spins on a thread of its own (a test's or a benchmark's, not :func:`run`'s):
    shut it down, join ``thread``, then destroy ``nodes`` and shut ``context`` down (rclpy's default
    context if None).  In this order: a node destroyed while the thread still spins makes its next
    ``spin_once`` raise InvalidHandle (``cannot use Destroyable``) on that thread."""
    executor.shutdown()
    thread.join(timeout)
    for node in nodes:
        node.destroy_node()
    rclpy.try_shutdown(context=context)


def make_executor(kind: str):
    """``single``, ``multi`` or ``events`` executor."""
    if kind == "single":
        return SingleThreadedExecutor()
    if kind == "multi":
        return MultiThreadedExecutor()
    if kind == "events":
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    raise ValueError(f"executor must be 'single', 'multi' or 'events', got {kind!r}")


def _log(name: str, level: str, text: str) -> None:
    # rclpy's logger needs a live context; this also works before init and after shutdown.
    print(f"[{level}] [{name}]: {text}", file=sys.stderr, flush=True)


def _autostart(node) -> bool:
    return node.has_parameter("autostart") and bool(node.get_parameter("autostart").value)


def run(factories: Sequence[Callable], args=None, executor: str = "single", spin_period: float = 0.1) -> int:
    """Construct ``factories`` (node classes or callables returning a node) and spin them; returns the exit code."""
    _stop.clear()
    previous = {s: signal.signal(s, lambda *_: request_stop()) for s in (signal.SIGINT, signal.SIGTERM)}
    faulthandler.register(signal.SIGUSR1, file=sys.stderr, all_threads=True)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    nodes, code = [], EXIT_OK
    ex = None
    try:
        try:
            for factory in factories:
                nodes.append(factory())
        except ParameterError as exc:
            _log(getattr(factory, "__name__", "node"), "FATAL", f"bad parameter: {exc}")
            return EXIT_PARAMETER
        ex = make_executor(executor if executor != "node" else getattr(nodes[0], "preferred_executor", "events"))
        _executor[:] = [ex]
        for node in nodes:
            ex.add_node(node)
        for node in nodes:
            if isinstance(node, LifecycleNode) and _autostart(node):
                bring_up(node)
        freeze_long_lived()        # the nodes are built (a lifecycle node freezes again once configured)
        while not _stop.is_set() and rclpy.ok():
            ex.spin_once(timeout_sec=spin_period)
        _stop_deadline(nodes)
        _drain(ex, nodes)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ParameterError, BringupError) as exc:
        _log(nodes[-1].get_name() if nodes else "node", "FATAL", str(exc))
        code = EXIT_PARAMETER if isinstance(exc, ParameterError) else EXIT_ERROR
    except Exception:  # noqa: BLE001 -- a callback raised: report it, stop every node cleanly, exit non-zero
        _log(", ".join(n.get_name() for n in nodes) or "node", "FATAL", traceback.format_exc())
        code = EXIT_ERROR
    finally:
        _stop_deadline(nodes)     # again: a stop after an exception, or the drain's time spent
        code = _stop_nodes(nodes, ex, code)
        for s, handler in previous.items():
            signal.signal(s, handler)
    return code


#: [s] how long a node's stop may take beyond its drain (acknowledgements: ACK_TIMEOUT per publisher)
STOP_GRACE = 20.0


def _stop_deadline(nodes) -> None:
    """Arm the stop's deadline (module doc, step 6): after it, tracebacks to stderr and exit code 1."""
    drain = max((getattr(n, "drain_on_stop", 0.0) for n in nodes), default=0.0)
    faulthandler.dump_traceback_later(drain + STOP_GRACE, exit=True, file=sys.stderr)


#: [s] a drain ends early once the nodes that count their messages received none for this long
DRAIN_QUIET = 0.25


def _drain(ex, nodes) -> None:
    """Keep handling what is already on its way after a stop request (the recorder's backlog).

    For at most the longest ``drain_on_stop`` [s] of the nodes, and, where nodes count what they
    receive (``messages_received``), only until ``DRAIN_QUIET`` passed without a new message: a
    recorder that lags behind a fast publisher catches up before it closes its file.
    """
    drain = max((getattr(n, "drain_on_stop", 0.0) for n in nodes), default=0.0)
    counted = [n for n in nodes if hasattr(n, "messages_received")]
    now = time.monotonic()
    end, last, changed = now + drain, sum(n.messages_received for n in counted), now
    while time.monotonic() < end and rclpy.ok():
        ex.spin_once(timeout_sec=0.01)
        if counted:
            total, now = sum(n.messages_received for n in counted), time.monotonic()
            if total != last:
                last, changed = total, now
            elif now - changed >= DRAIN_QUIET:
                return


def _stop_nodes(nodes, ex, code: int) -> int:
    for node in reversed(nodes):
        try:
            if isinstance(node, LifecycleNode):
                bring_down(node)
            elif hasattr(node, "safe_stop"):
                node.safe_stop()
        except Exception:  # noqa: BLE001 -- keep stopping the others; the failure is reported and changes the exit code
            _log(node.get_name(), "ERROR", "during shutdown:\n" + traceback.format_exc())
            code = code or EXIT_ERROR
    for node in nodes:   # what was published last (the safe command) reaches reliable readers first
        for pub in list(node.publishers):
            try:
                if not pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT)):
                    _log(node.get_name(), "WARN", f"{pub.topic_name}: readers did not acknowledge in time")
            except Exception as exc:  # noqa: BLE001 -- a publisher already gone cannot hold the stop
                _log(node.get_name(), "WARN", f"{pub.topic_name}: {exc}")
    _executor.clear()
    if ex is not None:
        ex.shutdown()
    for node in nodes:
        node.destroy_node()
    rclpy.try_shutdown()
    return code


#: executor of a node executable that names none: its node's ``preferred_executor``, else events
#: (see the module doc; ``TAIL_EXECUTOR`` overrides it)
DEFAULT_EXECUTOR = "node"


def main_for(*factories: Callable, executor: str | None = None) -> Callable:
    """A console-script ``main(args=None)`` running ``factories`` (exits with :func:`run`'s code).

    ``executor`` None: ``TAIL_EXECUTOR`` from the environment, else :data:`DEFAULT_EXECUTOR`."""
    def main(args=None):
        sys.exit(run(factories, args, executor or os.environ.get("TAIL_EXECUTOR", DEFAULT_EXECUTOR)))
    return main
