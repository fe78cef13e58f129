"""The overflow report and the Q-format what-if sweep (`make report`, docs/report.md).

collect   readers of the inputs: ranges.toml (via tools/iqp/config), make prove's per-proof
          results and summary, Frama-C Eva's ranges, make fuzz's observed ranges and errors,
          the IQmath accuracy table, robustness results
derive    derived intervals: mpmath.iv propagated from the input contracts through the
          reference equations (reference/)
quantities  the quantity list (contracted ranges and the intermediates on the EKF, odometry
          and VFH paths) and the per-quantity fields of reports/overflow.json
sweep     the what-if sweep (SWEEP=, SHARD=), cached per configuration
baseline  the diff against a baseline report (BASELINE=<file or git ref>)
render    overflow.md, overflow.html (self-contained, PNG plots inlined), overflow.json
"""
