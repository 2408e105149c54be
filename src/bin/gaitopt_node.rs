//! `gaitopt_node`: the gaitopt ROS 2 node.
//!
//! ```text
//! gaitopt_node [--ros-args --params-file config/gaitopt_node.yaml -p name:=value -r __ns:=/ns -r __node:=name]
//! ```
//!
//! The DDS domain is `ROS_DOMAIN_ID` (default 0). `GAITOPT_LOOPBACK_ONLY=1`
//! (or the parameter `loopback_only`) binds every socket to 127.0.0.1.
//! SIGINT, SIGTERM and SIGHUP stop it gracefully: requests in flight are
//! cancelled and answered `cancelled` first.

use gaitopt_ros::args::parse_ros_args;
use gaitopt_ros::node::{run, NodeConfig, ResultHook};
use gaitopt_ros::params::NodeParams;
use gaitopt_shm::GaitPublisher;
use std::sync::Mutex;
use std::time::Duration;

const DEFAULT_NODE: &str = "gaitopt";

fn env_flag(name: &str) -> bool {
    std::env::var(name)
        .map(|v| {
            matches!(
                v.trim().to_ascii_lowercase().as_str(),
                "1" | "true" | "yes" | "on"
            )
        })
        .unwrap_or(false)
}

fn main() {
    std::process::exit(real_main());
}

fn real_main() -> i32 {
    let args = match parse_ros_args(std::env::args().skip(1), DEFAULT_NODE) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("gaitopt_node: {e}");
            return 2;
        }
    };
    if args.other.iter().any(|a| a == "--help" || a == "-h") {
        println!(
            "gaitopt_node: the gaitopt ROS 2 node\n\nusage: gaitopt_node [--ros-args --params-file FILE -p NAME:=VALUE -r __ns:=/NS -r __node:=NAME --log-level LEVEL]\n\nenvironment: ROS_DOMAIN_ID (default 0), GAITOPT_LOOPBACK_ONLY=1 (127.0.0.1 only), RUST_LOG\nparameters: see config/gaitopt_node.yaml"
        );
        return 0;
    }
    let filter = std::env::var("RUST_LOG").unwrap_or_else(|_| {
        let level = args.log_level.clone().unwrap_or_else(|| "info".into());
        format!(
            "gaitopt={},rustdds=error,ros2_client=warn,warn",
            level.to_ascii_lowercase()
        )
    });
    // colour only on a terminal: logs written to files or journald stay plain
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::new(filter))
        .with_writer(std::io::stderr)
        .with_ansi(ansi)
        .init();
    if std::env::var_os("ROS_DISTRO").is_none() {
        // ros2-client compares it with the distro it was built for (kilted)
        std::env::set_var("ROS_DISTRO", "kilted");
    }
    let node_name = args
        .node_name
        .clone()
        .unwrap_or_else(|| DEFAULT_NODE.into());
    let namespace = args.namespace.clone().unwrap_or_else(|| "/".into());
    let full_name = format!("{}/{}", namespace.trim_end_matches('/'), node_name);
    let (mut params, warnings) = match NodeParams::resolve(&args, &full_name) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("gaitopt_node: {e}");
            return 2;
        }
    };
    for w in warnings {
        tracing::warn!("{w}");
    }
    if env_flag("GAITOPT_LOOPBACK_ONLY") {
        params.loopback_only = true;
    }
    let domain_id = match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => match v.trim().parse::<u16>() {
            Ok(d) if d <= 232 => d,
            _ => {
                eprintln!("gaitopt_node: ROS_DOMAIN_ID = `{v}`: must be an integer in [0, 232]");
                return 2;
            }
        },
        _ => 0,
    };
    let on_result: Option<ResultHook> = if params.publish_shm {
        shm_hook(&params.shm_service)
    } else {
        None
    };
    let config = NodeConfig {
        params,
        node_name,
        namespace,
        remaps: args.remaps.clone(),
        domain_id,
    };
    let rt = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("gaitopt_node: cannot start the async runtime: {e}");
            return 1;
        }
    };
    let result = rt.block_on(run(config, on_result, shutdown_signal()));
    // a solve still on the blocking pool stops at its next iteration
    rt.shutdown_timeout(std::time::Duration::from_secs(1));
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("gaitopt_node: {e}");
            1
        }
    }
}

/// The shared-memory publisher of `publish_shm` as a result hook. The node
/// handles SIGINT/SIGTERM itself; a background thread serves late
/// subscribers. Failing to open the service is logged and the node runs
/// without it; a failed publish is logged, never fatal.
fn shm_hook(service: &str) -> Option<ResultHook> {
    let mut publisher = match GaitPublisher::with_signal_handling(service, false) {
        Ok(p) => p,
        Err(e) => {
            tracing::error!("publish_shm: {e}; running without shared-memory output");
            return None;
        }
    };
    if let Err(e) = publisher.start_background_updates(Duration::from_millis(100)) {
        tracing::warn!(
            "publish_shm: cannot start the connection updates for late subscribers: {e}"
        );
    }
    tracing::info!("publishing every gait on shared-memory service `{service}`");
    // GaitPublisher is Send, not Sync
    let publisher = Mutex::new(publisher);
    Some(Box::new(move |sol| {
        let Ok(p) = publisher.lock() else {
            tracing::warn!("publish_shm: publisher lock poisoned; gait not published");
            return;
        };
        match p.publish(sol) {
            Ok(seq) => tracing::debug!(
                "published gait {seq} on shared memory `{}`",
                p.service_name()
            ),
            Err(e) => tracing::warn!("publish_shm: gait not published: {e}"),
        }
    }))
}

/// Resolves on SIGINT, SIGTERM or SIGHUP (or Ctrl-C off Unix): the node then
/// cancels every request in flight and replies `cancelled` before it exits.
async fn shutdown_signal() {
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
