"""The Python tools of emlog-ins (distribution ``emlog-ins-tools-py``, in ``tools/python``).

Modules, each runnable as ``python -m emlog_ins_tools.<module>`` where it has a command line:

* :mod:`.model_description` — the FMU's variables, units and display units, read from its
  ``modelDescription.xml`` (standard library only): the one source of every variable name the
  Python side uses;
* :mod:`.fmu` — drives ``EmLogIns.fmu`` through fmpy (:class:`~.fmu.Package`,
  :class:`~.fmu.Instance`) and reads the files ``emlog-ins-tools simulate`` writes;
* :mod:`.fmpy_input` — the input table of ``fmpy.simulate_fmu`` built the right way (aligned
  dtype, Boolean inputs) and the ``output_interval`` to use (the IMU period);
* :mod:`.paper_run` — the Python half of ``tools/run-paper``: the paper's scenario through the
  FMU, ``timeseries.csv``, ``summary.json`` and the figures of :mod:`.plots`;
* :mod:`.fmu_package` — zips a staged FMU reproducibly (``tools/build-fmu``; standard library
  only, run by the system ``python3``);
* :mod:`.fuzz_summary` — ``out/fuzz/summary.json`` of ``tools/fuzz`` (standard library only);
* :mod:`.bench` — the drivers and the report of ``tools/bench``.

Importing the package imports nothing but the standard library; fmpy, numpy and matplotlib are
imported by the modules that use them.
"""
