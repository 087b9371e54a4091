"""Writing noise grids to files and reading them back, callable from Python without the CLI.

One module per output, each with keyword arguments that name what they check:

* :mod:`.npy` -- ``npy.write(path, noise, shape, origin, step, resume=, overwrite=)``: one
  ``.npy`` file written slab by slab into reserved space (:mod:`.space`), atomic, with a record
  of its parameters and slab checksums beside it (:mod:`.npy_records`), resumable.
* :mod:`.exr` -- ``exr.write_slices(path, noise, shape, ..., axis=, half=, multipart=)``:
  an EXR frame sequence (:mod:`.exr_sequence`), one multi-part file, or one image, with the
  recipe in the headers (:mod:`.exr_headers`).
* :mod:`.zarr` -- ``zarr.write(...)`` / ``zarr.to_zarr(...)``: a chunked Zarr v3 store
  through Dask (:mod:`.dask`), chunk tasks handed out a bounded number at a time
  (:mod:`.task_window`, :mod:`.zarr_chunks`, :mod:`.zarr_store`), a group that xarray and
  OME-Zarr readers open (:mod:`.zarr_layout`); needs the ``scale`` extra.
* :mod:`.atlas` -- ``atlas.write_atlas(path, noise, shape, ..., tiles=)``: the z slices tiled
  row-major in one EXR image (game engines' flipbook / pseudo-volume textures).
* :mod:`.vti` -- ``vti.write(path, noise, shape, ...)``: VTK image data for ParaView (the ``vtk``
  extra).
* :mod:`.volumes` -- volumes read back (or generated) slice by slice, for previews.
* Fields: what every writer above stores with ``derivatives=1|2`` or a
  :class:`~pyperlin_cl.curl.CurlNoise` for the noise (a :class:`~pyperlin_cl.field.Field`):
  every component, the component axis first (.npy, Zarr), a channel per component (EXR,
  :mod:`.exr_fields`, named by :mod:`.channels`), named arrays (.vti, :mod:`.vti_fields`).

Writers return a :class:`~.summary.Written` and raise ``ValueError``, ``TypeError``,
``FileExistsError``, ... naming the Python parameter at fault,
:class:`~.errors.OutputBusy` when another run is writing the same output (each writer holds
its output's lock, :mod:`.locks`, for the whole run), or :class:`~.errors.IncompleteOutput`
when a run stops before its output is complete. Every file appears under its final name only
when complete (:mod:`.atomic`). The submodules are
imported on demand, so that importing this package loads neither OpenEXR, Dask nor VTK.
"""
