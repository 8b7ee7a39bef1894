"""Libraries of clips on Dask: index them, give them a style, render previews."""
