"""A route policy with mpc's search on top, as one controller file: the search of the mpc controller in MAP.pt
picks each stroke, the route policy's greedy strokes filling its plans' tails (controllers/route.py, "The
search on top"). The network, its prior and its card are BASE.pt's; the card gains `rollout` with the search.

    python tools/search_on_top.py jellymission/controllers/shipped/route-mpc-near.pt \
        jellymission/controllers/shipped/mpc.pt route-arrive.pt --within 6

With --within D (d0), the search picks the stroke only on a trip's last stretch: a route to the target or home
no longer than D.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from jellymission.controllers.period_map import FORMAT as MAP_FORMAT
from jellymission.controllers.route import FORMAT as ROUTE_FORMAT
from jellymission.controllers.route import with_rollout
from jellymission.files import read_format, write_text, write_torch
from jellymission.scales import D0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base", type=Path, help="the route policy (.pt) whose strokes fill the tails")
    parser.add_argument("map", type=Path, help="the mpc controller (a period-map .pt) whose search picks the stroke")
    parser.add_argument("out", type=Path, help="the controller file to write (.pt; its card beside it, .json)")
    parser.add_argument("--within", type=float, default=None,
                        help="search only on the last this many d0 of a route to the target or home (default: always)")
    args = parser.parse_args()
    payload = with_rollout(read_format(args.base, ROUTE_FORMAT, "route-policy"),
                           read_format(args.map, MAP_FORMAT, "period-map"),
                           None if args.within is None else args.within * D0)
    card = json.loads(payload["card"]["card"])
    card["rollout"]["base"], card["rollout"]["map"] = args.base.name, args.map.name
    payload["card"] = {"card": json.dumps(card)}
    write_torch(args.out, payload)
    write_text(args.out.with_suffix(".json"), json.dumps(card, indent=1))
    print(f"{args.out}: {args.base.name}'s network under {args.map.name}'s search")


if __name__ == "__main__":
    main()
