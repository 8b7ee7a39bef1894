"""Reading components numerically: style scores, the paper's 4.3 metrics, representation comparison."""
