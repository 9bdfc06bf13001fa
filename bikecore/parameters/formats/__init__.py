"""The parameter file formats, one module each, each with ``read`` and ``write``.

========================  =====================================================
``toml``                  bikecore's own TOML (``.toml``)
``txt``                   BicycleParameters' ``<Bike>Benchmark.txt`` (``.txt``)
``yaml``                  BicycleParameters' YAML parameter sets (``.yml``, ``.yaml``)
``bicycleparameters``     what BicycleParameters' two formats share
``measured``              measured, paper-style sets in TOML
========================  =====================================================

Each of ``toml``, ``txt`` and ``yaml`` has ``read(path, strict=False)``,
``text(pset)`` and ``write(pset, path, force=False)``, and ``measured`` the
same for a :class:`~bikecore.parameters.MeasuredSet`; which suffix is which
format is the one table :data:`bikecore.parameters.files.FORMATS`, through
which :func:`~bikecore.parameters.read_parameter_file`,
:func:`~bikecore.parameters.write_parameter_file` and
:func:`~bikecore.parameters.load` choose.
"""
