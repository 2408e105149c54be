//! `gaitopt_node`: the gaitopt ROS 2 node. The program is
//! [`gaitopt_ros::app`]; `gaitopt_node --help` for its usage.

fn main() {
    std::process::exit(gaitopt_ros::app::main());
}
