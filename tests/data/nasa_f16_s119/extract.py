"""Extract the static check cases of NASA's DAVE-ML F-16 into ``checkcases.json``.

Reads ``F16_aero.dml`` and ``F16_prop.dml`` (nasa/simupy-flight,
``NESC_data/All_models/F16_package/F16_S119_source/``) and keeps only their ``checkData``:
each static shot's inputs and expected outputs with units and tolerances, plus the units and
sign conventions the files declare for those variables. Nothing else of the files is kept.
Run by hand: ``python extract.py F16_aero.dml F16_prop.dml > checkcases.json``.
"""

from __future__ import annotations

import json
import re
import sys
import xml.etree.ElementTree as ET

NS = "{http://daveml.org/2010/DAVEML}"


def _variables(root) -> dict:
    """name -> {varID, units, sign} of every variable a check shot names."""
    out = {}
    for v in root.iter(NS + "variableDef"):
        entry = {"varID": v.get("varID"), "units": v.get("units")}
        if v.get("sign"):
            entry["sign"] = v.get("sign")
        out[v.get("name")] = entry
    return out


def _signals(parent) -> dict:
    out = {}
    for s in parent:
        entry = {"value": float(s.find(NS + "signalValue").text), "units": s.find(NS + "signalUnits").text}
        tol = s.find(NS + "tol")
        if tol is not None:
            entry["tol"] = float(tol.text)
        out[s.find(NS + "signalName").text] = entry
    return out


def extract(path: str) -> dict:
    root = ET.parse(path).getroot()
    header = root.find(NS + "fileHeader")
    shots = [
        {
            "name": shot.get("name"),
            "inputs": _signals(shot.find(NS + "checkInputs")),
            "outputs": _signals(shot.find(NS + "checkOutputs")),
        }
        for shot in root.iter(NS + "staticShot")
    ]
    names = {n for shot in shots for part in ("inputs", "outputs") for n in shot[part]}
    variables = {n: v for n, v in _variables(root).items() if n in names}
    return {
        "file_header_name": header.get("name"),
        "file_version": header.find(NS + "fileVersion").text.strip(),
        "variables": variables,
        "static_shots": shots,
    }


if __name__ == "__main__":
    aero, prop = sys.argv[1:3]
    text = json.dumps({"F16_aero.dml": extract(aero), "F16_prop.dml": extract(prop)}, indent=1)
    sys.stdout.write(re.sub(r"\{[^{}\[\]]*\}", lambda m: " ".join(m.group(0).split()), text) + "\n")
