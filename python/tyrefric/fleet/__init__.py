"""Fleet products from a batch output directory (``tyrefric batch``; docs/fleet.md).

``report.write_report(OUT)`` - the per car and day summary (``tyrefric fleet-report``);
``friction_map.build(OUT)`` - valid mu aggregated into road cells (``tyrefric friction-map``);
``geo`` - the local metric projection both the map and the simulator's GNSS use.
"""
