//! The `gaitopt_node` program: its command line, logging, the parameters,
//! the DDS domain from the environment, the tokio runtime, and [`run`]. The
//! binary (`src/bin/gaitopt_node.rs`) only calls [`main`].
//!
//! ```text
//! gaitopt_node [--ros-args --params-file config/gaitopt_node.yaml -p name:=value -r __ns:=/ns -r __node:=name]
//! gaitopt_node --print-params-markdown | --print-params-yaml | --help
//! ```
//!
//! The DDS domain is `ROS_DOMAIN_ID` (default 0). `GAITOPT_LOOPBACK_ONLY=1`
//! (or the parameter `loopback_only`) binds every socket to 127.0.0.1.
//! SIGINT, SIGTERM and SIGHUP stop it gracefully: requests in flight are
//! cancelled and answered `cancelled` first.
//!
//! [`run`]: crate::node::run

mod shm_hook;
mod signals;

use crate::args::{parse_ros_args, RosArgs};
use crate::node::{run, NodeConfig, ResultHook};
use crate::params::{self, NodeParams};

/// The node's name unless `-r __node:=` renames it.
const DEFAULT_NODE: &str = "gaitopt";

/// `--help`.
const USAGE: &str = "gaitopt_node: the gaitopt ROS 2 node\n\nusage: gaitopt_node [--ros-args --params-file FILE -p NAME:=VALUE -r __ns:=/NS -r __node:=NAME --log-level LEVEL]\n\nenvironment: ROS_DOMAIN_ID (default 0), GAITOPT_LOOPBACK_ONLY=1 (127.0.0.1 only), RUST_LOG\nparameters: see config/gaitopt_node.yaml, or print their reference with\n  gaitopt_node --print-params-markdown   (Markdown tables)\n  gaitopt_node --print-params-yaml       (the params file of the defaults)";

/// Run `gaitopt_node` with the process's arguments and environment until a
/// signal stops it; the exit code: 0 after a graceful stop, 2 for bad
/// arguments or parameters, 1 when the node could not run.
pub fn main() -> i32 {
    let args = match parse_ros_args(std::env::args().skip(1), DEFAULT_NODE) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("gaitopt_node: {e}");
            return 2;
        }
    };
    if args.other.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return 0;
    }
    // the parameter reference, generated from the declaration
    if args.other.iter().any(|a| a == "--print-params-yaml") {
        print!("{}", params::params_yaml());
        return 0;
    }
    if args.other.iter().any(|a| a == "--print-params-markdown") {
        print!("{}", params::markdown_reference());
        return 0;
    }
    init_logging(args.log_level.as_deref());
    if std::env::var_os("ROS_DISTRO").is_none() {
        // ros2-client compares it with the distro it was built for (kilted)
        std::env::set_var("ROS_DISTRO", "kilted");
    }
    let config = match node_config(&args) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let on_result: Option<ResultHook> = if config.params.publish_shm {
        shm_hook::shm_hook(&config.params.shm_service)
    } else {
        None
    };
    run_node(config, on_result)
}

/// Logs on stderr: `RUST_LOG`, else gaitopt's own at `--log-level` (default
/// info) and the middleware's warnings and errors only.
fn init_logging(log_level: Option<&str>) {
    let filter = std::env::var("RUST_LOG").unwrap_or_else(|_| {
        let level = log_level.unwrap_or("info");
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
}

/// The node's name, namespace, parameters and domain; `Err(2)` (reported)
/// for a bad parameter or `ROS_DOMAIN_ID`.
fn node_config(args: &RosArgs) -> Result<NodeConfig, i32> {
    let node_name = args
        .node_name
        .clone()
        .unwrap_or_else(|| DEFAULT_NODE.into());
    let namespace = args.namespace.clone().unwrap_or_else(|| "/".into());
    let full_name = format!("{}/{}", namespace.trim_end_matches('/'), node_name);
    let (mut params, warnings) = match NodeParams::resolve(args, &full_name) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("gaitopt_node: {e}");
            return Err(2);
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
                return Err(2);
            }
        },
        _ => 0,
    };
    Ok(NodeConfig {
        params,
        node_name,
        namespace,
        remaps: args.remaps.clone(),
        domain_id,
    })
}

/// Whether the environment variable `name` is set to a true value.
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

/// Run the node on a two-worker tokio runtime until a signal; the exit code.
fn run_node(config: NodeConfig, on_result: Option<ResultHook>) -> i32 {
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
    let result = rt.block_on(run(config, on_result, signals::shutdown_signal()));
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
