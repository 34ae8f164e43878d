"""Throughput measurements (evaluation backends, training, the factory's rollouts) behind ``benchmarks/``.

The scripts ``benchmarks/eval_throughput.py``, ``meta_throughput.py`` and ``factory_throughput.py``
parse their arguments and call :func:`.eval_throughput.measure`, :func:`.meta.measure` and
:func:`.factory.measure`; the figures they print are the ones quoted in the README.
"""
