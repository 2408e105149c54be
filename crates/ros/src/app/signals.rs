//! The signals that stop the node gracefully.

/// Resolves on SIGINT, SIGTERM or SIGHUP (or Ctrl-C off Unix): the node then
/// cancels every request in flight and replies `cancelled` before it exits.
pub(super) async fn shutdown_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        let (Ok(mut int), Ok(mut term), Ok(mut hup)) = (
            signal(SignalKind::interrupt()),
            signal(SignalKind::terminate()),
            signal(SignalKind::hangup()),
        ) else {
            tracing::error!("cannot install the signal handlers; stop the node with Ctrl-C");
            let _ = tokio::signal::ctrl_c().await;
            return;
        };
        let name = tokio::select! {
            _ = int.recv() => "SIGINT",
            _ = term.recv() => "SIGTERM",
            _ = hup.recv() => "SIGHUP",
        };
        tracing::info!("{name} received");
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}
