"""The transfer experiments as study functions: each takes one pydantic model of its arguments.

Registered by name in ``rein2_tiers.registry`` (kind ``study_function``) and called by
``kind: transfer`` study files (:mod:`rein2_tiers.study.transfer`): ``transfer-tops``
(:mod:`.tops`), ``transfer-adapt`` (:mod:`.adapt`), ``transfer-race`` (:mod:`.new_task`),
``cross-seed`` (:mod:`.cross_seed`) and the reports ``transfer-paired`` (:mod:`.paired`),
``transfer-report`` (:mod:`.report`). The baselines' side is ``race`` (:mod:`rein2_tiers.race.api`).
"""
