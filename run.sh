#!/usr/bin/env bash
# The main job on the bundled data: set up .venv (with ROS 2 from wheels), reproduce Table 3
# of the paper from its own numbers and by fitting the (synthetic) test records in bags/, with
# figures in out/, run the estimator over one bag offline (estimates to out/S3_estimates.mcap,
# drawn in out/figures), and end by replaying that bag through the ROS 2 node, printing its
# estimates as they arrive (the same as the offline run's).
set -euo pipefail
cd "$(dirname "$0")"
scripts/venv.sh
scripts/ros.sh
.venv/bin/rollover table3 --from-paper
echo
.venv/bin/rollover table3 --bags bags --figures out/figures
echo
echo "The online estimator offline over bags/S3.mcap, its predictions drawn:"
.venv/bin/rollover estimate bags/S3.mcap -o out/S3_estimates.mcap --plot out/figures/S3_estimates.png
echo
echo "Replaying bags/S3.mcap through the ROS 2 node (loopback only):"
export FASTDDS_DEFAULT_PROFILES_FILE="$PWD/rollover_ros/config/fastdds_loopback.xml"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-37}"
.venv/bin/rollover node --from-record bags/S3.mcap --print &
node=$!
trap 'kill -INT $node 2>/dev/null || true' EXIT
sleep 3
# every topic of the record (the node takes its roll rate, CG distances and GPS speed): the
# node's estimates are the offline run's above
.venv/bin/rollover replay bags/S3.mcap
sleep 1
kill -INT "$node"
wait "$node" || true
trap - EXIT
