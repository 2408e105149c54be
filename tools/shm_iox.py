"""The iceoryx2 subscriber both gaitopt shared-memory consumers open
(tools/shm_consumer.py for gaits, tools/shm_setpoint.py for setpoints): a
publish-subscribe service whose settings must equal the Rust publisher's
(crates/shm/src/), or iceoryx2 refuses to open it."""

from __future__ import annotations


class Subscriber:
    """A node, its service and a subscriber of `payload` on `service`."""

    def __init__(self, payload, service: str, node_name: str, *, history_size: int,
                 buffer_size: int, max_publishers: int, max_subscribers: int, max_nodes: int):
        import iceoryx2 as iox2

        self._iox2 = iox2
        iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
        self.node = iox2.NodeBuilder.new().name(iox2.NodeName.new(node_name)).create(iox2.ServiceType.Ipc)
        self.service = (
            self.node.service_builder(iox2.ServiceName.new(service))
            .publish_subscribe(payload)
            .history_size(history_size)
            .subscriber_max_buffer_size(buffer_size)
            .max_publishers(max_publishers)
            .max_subscribers(max_subscribers)
            .max_nodes(max_nodes)
            .open_or_create()
        )
        self.subscriber = self.service.subscriber_builder().buffer_size(buffer_size).create()

    def wait(self, seconds: float) -> bool:
        """Sleep; False on SIGINT/SIGTERM."""
        try:
            self.node.wait(self._iox2.Duration.from_millis(max(1, int(seconds * 1000))))
            return True
        except self._iox2.NodeWaitFailure:
            return False

    def close(self) -> None:
        """Release the subscriber, service and node (also done at exit)."""
        for attr in ("subscriber", "service", "node"):
            obj = getattr(self, attr, None)
            if obj is not None and hasattr(obj, "delete"):
                obj.delete()
            setattr(self, attr, None)
