#!/usr/bin/env python3
"""Send a throw's ROS 2 goal (`throw_at --ros2-out GOAL.json`) to a FollowJointTrajectory server.

`ros2 action send_goal ... "$(cat goal.json)"` cannot carry a throw: a goal at 500 Hz is
300-500 kB, over the kernel's 128 KiB limit on one argument. This script reads the file and sends
it through an rclpy action client instead:

    python3 tools/send_ros2_goal.py goal.json \
        --action /joint_trajectory_controller/follow_joint_trajectory

It first checks the file (the fields `throw_at` writes, every point as long as the joint names,
times strictly increasing from 0, nanoseconds in [0, 10^9)); `--check` does only that, without
ROS 2 (what CI runs). With ROS 2 sourced (rclpy, control_msgs, trajectory_msgs), it waits for the
action server, sends the goal, and prints the result's error code. Move the robot to the first
point before (its time_from_start is 0), and send the hand's open command yourself at the plan's
`open_command_time` after the motion starts: the message has no field for it.
"""

import argparse
import json
import sys


def load_goal(path):
    """The goal's trajectory as a dict, checked; raises ValueError naming what is wrong."""
    with open(path, encoding="utf-8") as f:
        goal = json.load(f)
    if list(goal) != ["trajectory"]:
        raise ValueError(f"{path}: expected one field 'trajectory', got {list(goal)}")
    t = goal["trajectory"]
    for key in ("header", "joint_names", "points"):
        if key not in t:
            raise ValueError(f"{path}: trajectory has no '{key}'")
    names, points = t["joint_names"], t["points"]
    if not names or not points:
        raise ValueError(f"{path}: no joints or no points")
    previous = -1.0
    for k, p in enumerate(points):
        for field in ("positions", "velocities", "accelerations"):
            if len(p[field]) != len(names):
                raise ValueError(
                    f"{path}: point {k}: {len(p[field])} {field} for {len(names)} joints"
                )
        d = p["time_from_start"]
        if not (isinstance(d["sec"], int) and isinstance(d["nanosec"], int)):
            raise ValueError(f"{path}: point {k}: time_from_start is not whole numbers")
        if not 0 <= d["nanosec"] < 10**9:
            raise ValueError(f"{path}: point {k}: nanosec {d['nanosec']} outside [0, 1e9)")
        time = d["sec"] + d["nanosec"] * 1e-9
        if k == 0 and time != 0:
            raise ValueError(f"{path}: the first point is at {time} s, not 0")
        if time <= previous:
            raise ValueError(f"{path}: point {k} at {time} s is not after the one before")
        previous = time
    return t


def send(trajectory, action, timeout):
    """Sends the trajectory as a FollowJointTrajectory goal; returns the result's error code."""
    import rclpy
    from builtin_interfaces.msg import Duration
    from control_msgs.action import FollowJointTrajectory
    from rclpy.action import ActionClient
    from trajectory_msgs.msg import JointTrajectoryPoint

    rclpy.init()
    node = rclpy.create_node("throwkit_send_goal")
    try:
        client = ActionClient(node, FollowJointTrajectory, action)
        if not client.wait_for_server(timeout_sec=timeout):
            raise RuntimeError(f"no action server at {action} within {timeout} s")
        goal = FollowJointTrajectory.Goal()
        goal.trajectory.joint_names = list(trajectory["joint_names"])
        for p in trajectory["points"]:
            point = JointTrajectoryPoint()
            point.positions = [float(v) for v in p["positions"]]
            point.velocities = [float(v) for v in p["velocities"]]
            point.accelerations = [float(v) for v in p["accelerations"]]
            point.effort = [float(v) for v in p["effort"]]
            d = p["time_from_start"]
            point.time_from_start = Duration(sec=d["sec"], nanosec=d["nanosec"])
            goal.trajectory.points.append(point)
        sent = client.send_goal_async(goal)
        rclpy.spin_until_future_complete(node, sent)
        handle = sent.result()
        if not handle.accepted:
            raise RuntimeError("the controller rejected the goal")
        result = handle.get_result_async()
        rclpy.spin_until_future_complete(node, result)
        return result.result().result.error_code
    finally:
        node.destroy_node()
        rclpy.shutdown()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("goal", help="the goal file (throw_at --ros2-out GOAL.json)")
    parser.add_argument(
        "--action",
        default="/joint_trajectory_controller/follow_joint_trajectory",
        help="the FollowJointTrajectory action (default: %(default)s)",
    )
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for it")
    parser.add_argument("--check", action="store_true", help="check the file only (no ROS 2)")
    args = parser.parse_args()
    try:
        trajectory = load_goal(args.goal)
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    points = trajectory["points"]
    last = points[-1]["time_from_start"]
    summary = (
        f"{args.goal}: {len(points)} points, {len(trajectory['joint_names'])} joints, "
        f"{last['sec'] + last['nanosec'] * 1e-9:.3f} s"
    )
    if args.check:
        print(summary + ": a valid goal")
        return 0
    try:
        code = send(trajectory, args.action, args.timeout)
    except ImportError as e:
        print(f"error: ROS 2 is not sourced ({e}); --check checks the file without it",
              file=sys.stderr)
        return 2
    except RuntimeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"{summary}: sent to {args.action}, error code {code}")
    return 0 if code == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
