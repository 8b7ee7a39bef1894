"""Libraries of clips on Dask: index them, give them a style, render previews.

- :mod:`~rtedit.batch.clips`: the clips of the inputs, their names, outputs and seeds
- :mod:`~rtedit.batch.engine`: the cluster, and clip-by-clip submission with results streamed back
- :mod:`~rtedit.batch.clip_info`, :mod:`~rtedit.batch.clip_transfer`, :mod:`~rtedit.batch.clip_render`:
  what a worker does for one clip
- :mod:`~rtedit.batch.library_info`, :mod:`~rtedit.batch.library_transfer`,
  :mod:`~rtedit.batch.library_render`: the three commands' runs over a library
- :mod:`~rtedit.batch.resumable` and :mod:`~rtedit.batch.manifest`: runs into an output folder that a rerun
  resumes
- :mod:`~rtedit.batch.tables`, :mod:`~rtedit.batch.contact_sheet`, :mod:`~rtedit.batch.progress`: what a
  run writes and shows
"""
