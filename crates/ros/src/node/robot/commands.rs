//! `~/cmd_vel`: the walking speed command of the setpoint stream.

use super::libraries::Libraries;
use crate::msgs::Twist;
use crate::setpoint::{Control, Throttle};
use ros2_client::Subscription;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tracing::warn;

/// `~/cmd_vel`: `linear.x` (m/s) to the stream; everything else of the
/// Twist is ignored, with a throttled warning when it is not zero.
pub(super) async fn command_loop(sub: Subscription<Twist>, libs: Arc<Libraries>) {
    let Some(control) = libs.control.clone() else {
        return;
    };
    let mut other_warn = Throttle::new(Duration::from_secs(1));
    let mut err_warn = Throttle::new(Duration::from_secs(1));
    loop {
        match sub.async_take().await {
            Ok((twist, _)) => {
                let t = twist;
                if [
                    t.linear.y,
                    t.linear.z,
                    t.angular.x,
                    t.angular.y,
                    t.angular.z,
                ]
                .iter()
                .any(|v| *v != 0.0)
                {
                    if let Some(n) = other_warn.pass(Instant::now()) {
                        warn!("cmd_vel: only linear.x (forward speed, m/s) is used; linear.y/z and angular are ignored (the biped walks straight) ({n} more not shown)");
                    }
                }
                if control.send(Control::Command(t.linear.x)).is_err() {
                    return;
                }
            }
            Err(e) => {
                if let Some(n) = err_warn.pass(Instant::now()) {
                    warn!("cmd_vel: a message could not be read: {e:?} ({n} more not shown)");
                }
                tokio::time::sleep(Duration::from_millis(1)).await;
            }
        }
    }
}
