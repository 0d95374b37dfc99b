"""A study's storage read from memory and written through to its database.

Optuna's samplers read every trial of the study at each ask; from SQLite through SQLAlchemy a
read of a 60-trial study costs about 20 ms of Python, three reads an ask. On a 2-core machine
that work competes with the flights for the cores, and it was most of a tuning study's overhead
over its flights (docs/tune.md). :class:`MirroredStorage` keeps the study in an Optuna
``InMemoryStorage`` for every read and applies every write to the database as well, in the
same order, so the database always holds what the study holds (``--resume``, Ctrl-C and
``optuna-dashboard`` see the same study) while no read touches it.

Only for a database that one process owns (the default ``DIR/study.db``): a study shared by
several processes through ``--storage`` must read the database, to see the others' trials.
"""

from __future__ import annotations

from collections.abc import Container, Sequence
from typing import Any

import optuna
from optuna.distributions import BaseDistribution
from optuna.storages import BaseStorage, InMemoryStorage
from optuna.study import StudyDirection
from optuna.trial import FrozenTrial, TrialState


class MirroredStorage(BaseStorage):
    """``database``'s studies and trials, loaded once into memory; reads from memory, writes to both.

    Study and trial ids differ between the two stores; the maps ``_study`` and ``_trial`` take a
    memory id to the database's. Trial numbers agree, since both number a study's trials in the
    order they are created.
    """

    def __init__(self, database: BaseStorage) -> None:
        self._db = database
        self._mem = InMemoryStorage()
        self._study: dict[int, int] = {}
        self._trial: dict[int, int] = {}
        for summary in database.get_all_studies():
            sid = self._mem.create_new_study(summary.directions, summary.study_name)
            self._study[sid] = summary._study_id
            for key, value in database.get_study_user_attrs(summary._study_id).items():
                self._mem.set_study_user_attr(sid, key, value)
            for key, value in database.get_study_system_attrs(summary._study_id).items():
                self._mem.set_study_system_attr(sid, key, value)
            for trial in database.get_all_trials(summary._study_id, deepcopy=False):
                self._trial[self._mem.create_new_trial(sid, template_trial=trial)] = trial._trial_id

    # studies
    def create_new_study(self, directions: Sequence[StudyDirection], study_name: str | None = None) -> int:
        sid = self._mem.create_new_study(directions, study_name)
        self._study[sid] = self._db.create_new_study(directions, self._mem.get_study_name_from_id(sid))
        return sid

    def delete_study(self, study_id: int) -> None:
        self._mem.delete_study(study_id)
        self._db.delete_study(self._study.pop(study_id))

    def set_study_user_attr(self, study_id: int, key: str, value: Any) -> None:
        self._mem.set_study_user_attr(study_id, key, value)
        self._db.set_study_user_attr(self._study[study_id], key, value)

    def set_study_system_attr(self, study_id: int, key: str, value: Any) -> None:
        self._mem.set_study_system_attr(study_id, key, value)
        self._db.set_study_system_attr(self._study[study_id], key, value)

    def get_study_id_from_name(self, study_name: str) -> int:
        return self._mem.get_study_id_from_name(study_name)

    def get_study_name_from_id(self, study_id: int) -> str:
        return self._mem.get_study_name_from_id(study_id)

    def get_study_directions(self, study_id: int) -> list[StudyDirection]:
        return self._mem.get_study_directions(study_id)

    def get_study_user_attrs(self, study_id: int) -> dict[str, Any]:
        return self._mem.get_study_user_attrs(study_id)

    def get_study_system_attrs(self, study_id: int) -> dict[str, Any]:
        return self._mem.get_study_system_attrs(study_id)

    def get_all_studies(self) -> list[optuna.study.FrozenStudy]:
        return self._mem.get_all_studies()

    # trials
    def create_new_trial(self, study_id: int, template_trial: FrozenTrial | None = None) -> int:
        tid = self._mem.create_new_trial(study_id, template_trial=template_trial)
        self._trial[tid] = self._db.create_new_trial(self._study[study_id], template_trial=self._mem.get_trial(tid))
        return tid

    def set_trial_param(
        self, trial_id: int, param_name: str, param_value_internal: float, distribution: BaseDistribution
    ) -> None:
        self._mem.set_trial_param(trial_id, param_name, param_value_internal, distribution)
        self._db.set_trial_param(self._trial[trial_id], param_name, param_value_internal, distribution)

    def get_trial_id_from_study_id_trial_number(self, study_id: int, trial_number: int) -> int:
        return self._mem.get_trial_id_from_study_id_trial_number(study_id, trial_number)

    def set_trial_state_values(self, trial_id: int, state: TrialState, values: Sequence[float] | None = None) -> bool:
        updated = self._mem.set_trial_state_values(trial_id, state, values)
        if updated:
            self._db.set_trial_state_values(self._trial[trial_id], state, values)
        return updated

    def set_trial_intermediate_value(self, trial_id: int, step: int, intermediate_value: float) -> None:
        self._mem.set_trial_intermediate_value(trial_id, step, intermediate_value)
        self._db.set_trial_intermediate_value(self._trial[trial_id], step, intermediate_value)

    def set_trial_user_attr(self, trial_id: int, key: str, value: Any) -> None:
        self._mem.set_trial_user_attr(trial_id, key, value)
        self._db.set_trial_user_attr(self._trial[trial_id], key, value)

    def set_trial_system_attr(self, trial_id: int, key: str, value: Any) -> None:
        self._mem.set_trial_system_attr(trial_id, key, value)
        self._db.set_trial_system_attr(self._trial[trial_id], key, value)

    def get_trial(self, trial_id: int) -> FrozenTrial:
        return self._mem.get_trial(trial_id)

    def get_all_trials(
        self, study_id: int, deepcopy: bool = True, states: Container[TrialState] | None = None
    ) -> list[FrozenTrial]:
        return self._mem.get_all_trials(study_id, deepcopy=deepcopy, states=states)
