"""``rollover ingest`` and ``rollover inspect``: instrument data into one test record."""

from __future__ import annotations

import argparse
import sys

from ingest.bag import BagTopics
from ingest.errors import IngestError
from ingest.inspect import describe_record
from ingest.mcap_record import write_record
from ingest.readers import IngestOptions, read_inputs
from rollover_ros.commands.arg_types import finite_float

FORMATS = """\
Inputs (any number; each channel from one of them):
  folder with test.yaml + CSVs   video analysis / spreadsheet export (see README: schema)
  folder with *.mme              ISO-MME data set (vehicle roll-rate channel ..VEHC......AVX.)
  .log .asc .blf .trc            CAN log (candump, Vector ASC/BLF, PEAK TRC) + --dbc/--map
  .mcap .db3 .bag, bag folder    ROS bag: sensor_msgs/Imu, can_msgs/Frame, NavSatFix,
                                 TwistStamped (topics found by type, or --*-topic)
  .log .nmea .txt with NMEA      GPS speed (RMC, VTG, GGA), used before trip only
  .mcap from rollover ingest     a test record
Shipped DBCs: --dbc rr3k (the project's high-range roll-rate sensor, 0.1 deg/s, +-3276.7
deg/s) and --dbc oxts (OxTS RT default layout; AngRateX clips at +-327.67 deg/s).
Samples that are clipped, stuck, garbage, without GPS fix or after trip (GPS) are flagged,
reported, and left out of fits; units are SI inside (rad/s, rad, m, m/s).
"""


def add_input_options(p: argparse.ArgumentParser) -> None:
    """The inputs and the options of reading them (shared by ingest, inspect and fit)."""
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="input files or folders")
    p.add_argument("--dbc", help="DBC for CAN inputs: a file, or rr3k / oxts (shipped)")
    p.add_argument("--map", dest="signal_map", metavar="FILE",
                   help="signal map (YAML: which message/signal is which channel, sign); "
                        "default: the shipped map of a shipped DBC")
    p.add_argument("--imu-topic", help="bag topic of sensor_msgs/msg/Imu (roll rate)")
    p.add_argument("--can-topic", help="bag topic of can_msgs/msg/Frame")
    p.add_argument("--fix-topic", help="bag topic of sensor_msgs/msg/NavSatFix")
    p.add_argument("--twist-topic", help="bag topic of geometry_msgs/msg/TwistStamped (GPS)")
    p.add_argument("--roll-rate-topic",
                   help="where a bag has both Imu and CAN frames: the topic the roll rate "
                        "comes from")
    p.add_argument("--test-id", help="test id where no input gives one")
    p.add_argument("--trip-time", type=finite_float, metavar="S",
                   help="roll initiation time on the inputs' clock, s (else given by "
                        "test.yaml or detected: roll angle reaching 45 deg)")
    p.add_argument("--roll-direction", choices=("right", "left"),
                   help="the side the vehicle rolled onto (default: from the data)")


def ingest_options(args: argparse.Namespace) -> IngestOptions:
    """The reading options given on the command line."""
    return IngestOptions(
        dbc=args.dbc, signal_map=args.signal_map,
        topics=BagTopics(imu=args.imu_topic, can=args.can_topic, navsatfix=args.fix_topic,
                         twist=args.twist_topic, roll_rate=args.roll_rate_topic),
        test_id=args.test_id, trip_time_s=args.trip_time,
        roll_direction={"right": 1, "left": -1}.get(args.roll_direction or ""),
    )


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``ingest`` and ``inspect``."""
    p = sub.add_parser("ingest", help="turn instrument data into one test record (MCAP)",
                       description="Read instrument data and write one test record: a rosbag2 "
                                   "MCAP file (standard messages; metadata in its custom "
                                   "data) that Foxglove and rosbags open.\n\n" + FORMATS,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p)
    p.add_argument("-o", "--output", required=True, metavar="RECORD.mcap",
                   help="the record to write (written whole or not at all)")
    p.set_defaults(run=run_ingest)
    q = sub.add_parser("inspect", help="show what a record or raw input holds",
                       description="Print what a test record or raw inputs hold: channels, "
                                   "rates, duration, flagged samples with their time ranges, "
                                   "events, measured totals, warnings.\n\n" + FORMATS,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(q)
    q.set_defaults(run=run_inspect)


def run_ingest(args: argparse.Namespace) -> int:
    """Read the inputs, write the record, print its summary. Raises IngestError."""
    if not args.output.lower().endswith(".mcap"):
        raise IngestError(f"{args.output}: the record is an MCAP file; name it *.mcap")
    record = read_inputs(args.inputs, ingest_options(args))
    write_record(record, args.output)
    print(describe_record(record))
    print(f"wrote {args.output}", file=sys.stderr)
    return 0


def run_inspect(args: argparse.Namespace) -> int:
    """Print what the inputs hold. Raises IngestError."""
    print(describe_record(read_inputs(args.inputs, ingest_options(args))))
    return 0
