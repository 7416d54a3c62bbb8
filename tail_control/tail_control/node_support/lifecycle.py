"""Bring lifecycle nodes to ACTIVE without the ``ros2 lifecycle`` command line.

Local (same process): :func:`bring_up` calls ``trigger_configure`` then
``trigger_activate`` and raises :class:`BringupError` naming the node and the
transition that failed.  :func:`bring_down` sends an active node through
deactivate (the hardware-facing nodes put out their safe command there) and
shutdown.

Remote (other processes, e.g. from a launch script): :class:`LifecycleClient`
calls the standard ``<node>/get_state`` and ``<node>/change_state`` services
(lifecycle_msgs), exactly what ``ros2 lifecycle set <node> configure`` does.
"""
from __future__ import annotations

import time

import rclpy
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn


class BringupError(RuntimeError):
    """A lifecycle transition failed or timed out; the message names the node and the transition, ``node``
    the node's name."""

    def __init__(self, message: str, node: str):
        super().__init__(message)
        self.node = node


def state_of(node: LifecycleNode) -> str:
    """The current primary state label of a local lifecycle node ('unconfigured', 'inactive', 'active', ...)."""
    return node._state_machine.current_state[1]


def bring_up(node: LifecycleNode) -> None:
    """configure + activate a local lifecycle node (no-op for the steps already done)."""
    for label, trigger, before in (("configure", node.trigger_configure, "unconfigured"),
                                   ("activate", node.trigger_activate, "inactive")):
        if state_of(node) != before:
            continue
        result = trigger()
        if result != TransitionCallbackReturn.SUCCESS:
            raise BringupError(f"node '{node.get_name()}': {label} failed ({result.name}); "
                               f"now {state_of(node)}", node=node.get_name())


def bring_down(node: LifecycleNode) -> None:
    """deactivate (if active) then shutdown a local lifecycle node; never raises on a finalized node."""
    if state_of(node) == "active":
        node.trigger_deactivate()
    if state_of(node) in ("unconfigured", "inactive", "active"):
        node.trigger_shutdown()


TRANSITIONS = {"configure": (Transition.TRANSITION_CONFIGURE, State.PRIMARY_STATE_UNCONFIGURED,
                             State.PRIMARY_STATE_INACTIVE),
               "activate": (Transition.TRANSITION_ACTIVATE, State.PRIMARY_STATE_INACTIVE,
                            State.PRIMARY_STATE_ACTIVE)}
#: seconds a request may go unanswered before it is asked again.  Fast DDS can lose the first request
#: or its answer while the two sides are still being matched (``wait_for_service`` already true; ros2
#: rmw_fastrtps#390, rclcpp#1152): one lost GetState failed a bring-up after its full 20 s.
ASK_AGAIN_AFTER = 2.0


class LifecycleClient:
    """Drives the lifecycle services of remote nodes from a helper node of the caller.

    A request without an answer after :data:`ASK_AGAIN_AFTER` is repeated: ``get_state`` at once (it changes
    nothing); a transition only once ``get_state`` shows the node still in the state it starts from (the
    request was lost), and an answer of failure is checked the same way (a repeated request fails if the
    first one already went through).
    """

    def __init__(self, node, executor=None):
        self.node = node
        self.executor = executor
        self._clients = {}

    def _client(self, name: str, kind, end: float, timeout: float):
        service = f"{name}/{'get_state' if kind is GetState else 'change_state'}"
        client = self._clients.get(service)
        if client is None:
            client = self._clients[service] = self.node.create_client(kind, service)
        while not client.wait_for_service(timeout_sec=0.1):
            if time.monotonic() > end:
                raise BringupError(f"node '{name}': service {service} not available after {timeout:.0f} s", node=name)
        return client

    def _answer(self, client, future, end: float):
        """The future's result, waiting at most ASK_AGAIN_AFTER (and not past ``end``); None if unanswered."""
        rclpy.spin_until_future_complete(self.node, future, executor=self.executor,
                                         timeout_sec=max(0.05, min(ASK_AGAIN_AFTER, end - time.monotonic())))
        if future.done():
            return future.result()
        client.remove_pending_request(future)
        return None

    def state(self, name: str, timeout: float = 10.0) -> int:
        """The primary state id (lifecycle_msgs/State) of remote node ``name`` (full name, e.g. '/inner_loop')."""
        end = time.monotonic() + timeout
        client = self._client(name, GetState, end, timeout)
        while (answer := self._answer(client, client.call_async(GetState.Request()), end)) is None:
            if time.monotonic() >= end:
                raise BringupError(f"node '{name}': get_state gave no answer within {timeout:.0f} s", node=name)
        return answer.current_state.id

    def transition(self, name: str, label: str, timeout: float = 60.0) -> None:
        """Trigger ``label`` ('configure' or 'activate') on remote node ``name``; BringupError if it fails."""
        transition_id, before, goal = TRANSITIONS[label]
        end = time.monotonic() + timeout
        client = self._client(name, ChangeState, end, timeout)
        req = ChangeState.Request()
        req.transition.id = transition_id
        future = client.call_async(req)
        while True:
            rclpy.spin_until_future_complete(self.node, future, executor=self.executor,
                                             timeout_sec=max(0.05, min(ASK_AGAIN_AFTER, end - time.monotonic())))
            if future.done() and future.result().success:
                return
            if not future.done() and time.monotonic() >= end:
                client.remove_pending_request(future)
                raise BringupError(f"node '{name}': {label} gave no answer within {timeout:.0f} s", node=name)
            now = self.state(name, max(0.1, end - time.monotonic()))
            if now == goal:          # done; its answer was lost, or this was a repeat
                client.remove_pending_request(future)
                return
            if future.done():
                raise BringupError(f"node '{name}': {label} failed (see the node's log)", node=name)
            if now == before:        # the request never arrived: ask again
                client.remove_pending_request(future)
                future = client.call_async(req)
            # otherwise the transition is under way: keep waiting for its answer

    def bring_up(self, name: str, timeout: float = 60.0) -> None:
        """configure (if unconfigured) then activate (if inactive); BringupError on a failed transition."""
        for label, (_, before, _) in TRANSITIONS.items():
            if self.state(name, timeout) == before:
                self.transition(name, label, timeout)
        if self.state(name, timeout) != State.PRIMARY_STATE_ACTIVE:
            raise BringupError(f"node '{name}': not active after configure + activate", node=name)


def main(argv=None) -> int:
    """``lifecycle_bringup NODE... [--timeout S]``: configure + activate remote lifecycle nodes, in order."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="lifecycle_bringup", description=main.__doc__)
    parser.add_argument("nodes", nargs="+", help="node names, e.g. /inner_loop")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per node (default 60)")
    args = parser.parse_args(rclpy.utilities.remove_ros_args(sys.argv if argv is None else argv)[1:])
    rclpy.init(args=argv)
    node = rclpy.create_node("lifecycle_bringup")
    try:
        client = LifecycleClient(node)
        for name in args.nodes:
            client.bring_up(name if name.startswith("/") else "/" + name, args.timeout)
            print(f"lifecycle_bringup: {name} active", flush=True)
        return 0
    except BringupError as exc:
        print(f"lifecycle_bringup: {exc}", file=sys.stderr, flush=True)
        return 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
