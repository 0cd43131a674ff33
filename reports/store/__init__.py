"""The results store and sweeps: cases (:mod:`.cases`), the per-case HDF5 store
(:mod:`.store`), sweeps over a process pool or Dask (:mod:`.sweep`), SPH snapshots
in SWIFT's layout (:mod:`.snapshot`, :mod:`.swift_layout`; any layout is read by
:mod:`.snapshot_read`), all written by the one atomic HDF5 writer (:mod:`.atomic`)."""
