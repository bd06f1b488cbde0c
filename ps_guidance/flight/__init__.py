"""Offline closed-loop (and open-loop) flight simulation of the launch guidance (no ROS).

:mod:`.cases` names the flights (Rea's Cases I–IV, ours, dispersed variants), :mod:`.simulator` flies
them against the truth model, :mod:`.report` turns a flight into Rea's Tables 8.2–8.5 and a JSON record.
"""
from .cases import CASES, FlightCase, case_named
from .report import FlightReport, format_table, report_of
from .simulator import FlightResult, fly

__all__ = ["CASES", "FlightCase", "FlightReport", "FlightResult", "case_named", "fly", "format_table", "report_of"]
