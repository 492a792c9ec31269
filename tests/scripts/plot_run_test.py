#!/usr/bin/python3
"""The pure helpers of scripts/plot_run.py against hand-computed values.

Run by ctest (tests/scripts/CMakeLists.txt): /usr/bin/python3 plot_run_test.py SCRIPTS_DIR
"""

import json
import math
import os
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, sys.argv.pop(1) if len(sys.argv) > 1 else "scripts")
import plot_run  # noqa: E402


class EnvelopeTest(unittest.TestCase):
    def test_min_and_max_per_window(self):
        # x over [0, 8] in 2 windows of width 4: [0, 4) holds x = 0..3, [4, 8] holds x = 4..8.
        x = np.arange(9.0)
        y = np.array([1, -2, 5, 0, 3, 3, -1, 7, 2], dtype=float)
        c, lo, hi = plot_run.envelope(x, y, 2)
        np.testing.assert_allclose(c, [2.0, 6.0])
        np.testing.assert_allclose(lo, [-2.0, -1.0])
        np.testing.assert_allclose(hi, [5.0, 7.0])

    def test_empty_windows_are_left_out_and_order_does_not_matter(self):
        x = np.array([9.0, 0.0, 1.0])  # windows of width 3: [0, 3), [3, 6) empty, [6, 9]
        y = np.array([4.0, 2.0, -1.0])
        c, lo, hi = plot_run.envelope(x, y, 3)
        np.testing.assert_allclose(c, [1.5, 7.5])
        np.testing.assert_allclose(lo, [-1.0, 4.0])
        np.testing.assert_allclose(hi, [2.0, 4.0])

    def test_non_finite_samples_are_ignored(self):
        c, lo, hi = plot_run.envelope([0, 1, 2, 3], [1, math.nan, 3, math.inf], 1)
        np.testing.assert_allclose((c, lo, hi), ([1.0], [1.0], [3.0]))


class BridgeOscillationsTest(unittest.TestCase):
    def test_crests_are_joined_by_straight_lines(self):
        # Maxima with crests at windows 1 and 3 (2 > 0 and 2 >= 1; 3 > 1 and 3 >= 0): window 2
        # gets the line's 2.5. The minima have troughs at 1 and 3 likewise: window 2 gets -2.5.
        hi = np.array([0.0, 2.0, 1.0, 3.0, 0.0])
        lo = -hi
        lower, upper = plot_run.bridge_oscillations(lo, hi, 2)
        np.testing.assert_allclose(upper, [0.0, 2.0, 2.5, 3.0, 0.0])
        np.testing.assert_allclose(lower, [0.0, -2.0, -2.5, -3.0, 0.0])

    def test_crests_beyond_the_reach_are_not_joined(self):
        # Crests 4 windows apart, a valley 3 windows wide: neither joined nor closed (closing
        # over reach + 1 = 3 windows fills valleys up to 2 wide).
        hi = np.array([0.0, 2.0, 1.0, 1.0, 1.0, 3.0, 0.0])
        lower, upper = plot_run.bridge_oscillations(-hi, hi, 2)
        np.testing.assert_allclose(upper, hi)
        np.testing.assert_allclose(lower, -hi)

    def test_a_monotone_signal_keeps_its_edges(self):
        hi = np.array([0.0, 1.0, 2.0, 4.0, 8.0])
        lo = hi - 0.5
        lower, upper = plot_run.bridge_oscillations(lo, hi, 4)
        np.testing.assert_allclose(upper, hi)
        np.testing.assert_allclose(lower, lo)

    def test_a_lone_peak_is_not_drawn_as_a_band(self):
        # A snatch load: flat, one narrow peak, flat. Closing the minima would fill the narrow
        # "valley" of -lo at the peak (lower 0.9 under 8.9); the maxima have nothing to bridge,
        # so neither edge moves.
        hi = np.array([1.0, 1.0, 1.0, 9.0, 1.0, 1.0, 1.0])
        lo = hi - 0.1
        lower, upper = plot_run.bridge_oscillations(lo, hi, 4)
        np.testing.assert_allclose(upper, hi)
        np.testing.assert_allclose(lower, lo)

    def test_a_comb_is_closed(self):
        # An oscillation near the window's period: most windows hold a crest (10), some none
        # (4, 6), with ties that give no crest to join; closing over 3 windows fills the gaps.
        hi = np.array([10.0, 10.0, 4.0, 10.0, 10.0, 10.0, 6.0, 10.0, 10.0])
        lo = -hi
        lower, upper = plot_run.bridge_oscillations(lo, hi, 2)
        np.testing.assert_allclose(upper, np.full(9, 10.0))
        np.testing.assert_allclose(lower, np.full(9, -10.0))


class OpeningWindowTest(unittest.TestCase):
    def test_snatch_to_the_first_open_sample(self):
        t = np.arange(7.0)
        status = np.array(
            ["stowed", "stowed", "inflating", "inflating", "open", "open", "released"]
        )
        self.assertEqual(plot_run.opening_window(t, status), (2.0, 4.0, True))

    def test_released_before_full_inflation(self):
        t = np.arange(4.0)
        status = np.array(["stowed", "inflating", "inflating", "released"])
        self.assertEqual(plot_run.opening_window(t, status), (1.0, 2.0, False))

    def test_never_deployed(self):
        self.assertIsNone(plot_run.opening_window(np.arange(2.0), np.array(["stowed"] * 2)))


class CanopyAxisAnglesTest(unittest.TestCase):
    def check(self, pitch, yaw, tilt, north, east):
        got = plot_run.canopy_axis_angles(np.array([pitch]), np.array([yaw]))
        np.testing.assert_allclose([g[0] for g in got], [tilt, north, east], atol=1e-9)

    def test_hanging_straight_up_whatever_the_yaw(self):
        # pitch -90 deg: x_C (apex to confluence) points down, the apex straight up; the yaw is
        # arbitrary there (gimbal lock) and must not matter.
        for yaw in (-180.0, -37.0, 0.0, 90.0, 179.0):
            self.check(-90.0, yaw, 0.0, 0.0, 0.0)

    def test_tilted_towards_south(self):
        # pitch -60, yaw 0: x_C = (cos 60, 0, sin 60) (north, down), the apex a = -x_C leans
        # south by 30 deg from the vertical.
        self.check(-60.0, 0.0, 30.0, -30.0, 0.0)

    def test_tilted_towards_west(self):
        # yaw 90: x_C = (0, cos 60, sin 60): the apex leans west by 30 deg.
        self.check(-60.0, 90.0, 30.0, 0.0, -30.0)

    def test_nearly_horizontal_axis(self):
        # pitch -10, yaw 180: x_C = (-cos 10, 0, sin 10) (north, east, down) points south and
        # a little down, the apex north and a little up: 80 deg from the vertical. (At exactly 90
        # deg the leans are undefined, as a pendulum's plane angles are: not a canopy's state.)
        self.check(-10.0, 180.0, 80.0, 80.0, 0.0)

    def test_diagonal_lean(self):
        # pitch -45, yaw -135 (x_C towards south-west and down): a = (1/2, 1/2, up 1/sqrt 2);
        # tilt 45 deg, each plane's lean atan((1/2) / (1/sqrt 2)) = 35.26 deg.
        lean = math.degrees(math.atan(math.sqrt(0.5)))
        self.check(-45.0, -135.0, 45.0, lean, lean)


class GroupCloseTest(unittest.TestCase):
    def test_side_by_side_names_widen_the_label(self):
        # 0.0 takes [0, 0.02); 0.01 joins and the label takes [0, 0.04); 0.025 joins.
        positions = [0.50, 0.0, 0.01, 0.025, 0.9]
        self.assertEqual(plot_run.group_close(positions, 0.02), [[1, 2, 3], [0], [4]])

    def test_one_line_labels_span_less_than_the_gap(self):
        positions = [0.50, 0.0, 0.01, 0.025, 0.9]
        self.assertEqual(plot_run.group_close(positions, 0.02, side_by_side=False),
                         [[1, 2], [3], [0], [4]])


class EventsFromStatusesTest(unittest.TestCase):
    def test_status_and_stage_changes(self):
        t = np.arange(6.0)
        statuses = {"d": np.array(["stowed", "inflating", "inflating", "open", "open", "released"])}
        stages = {"d": np.array([0, 1, 2, 2, 2, 2], dtype=float)}
        names = [(n, te) for n, te, _ in plot_run.events_from_statuses(t, statuses, stages)]
        self.assertEqual(names, [("d_snatch", 1.0), ("d_stage2", 2.0), ("d_open", 3.0),
                                 ("d_released", 5.0)])


class ReadRunInfoTest(unittest.TestCase):
    def read(self, info):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "run.json")
            with open(path, "w") as f:
                f.write(info if isinstance(info, str) else json.dumps(info))
            return plot_run.read_run_info(path)

    def test_mission_model_and_events(self):
        info = {"mission": 'ARD "1998"', "mission_file": "ard.yaml", "model": "SM2",
                "events": [{"name": "drogue_snatch", "time_s": 3.34, "altitude_m": 13430.0,
                            "what": "snatch drogue"},
                           {"name": "odd", "time_s": None, "altitude_m": None, "what": ""}]}
        self.assertEqual(self.read(info), ('ARD "1998"', "SM2", [("drogue_snatch", 3.34)]))

    def test_not_a_run_description(self):
        with self.assertRaises(plot_run.InputError):
            self.read("{not json")
        with self.assertRaises(plot_run.InputError):
            self.read({"mission": "ARD", "events": []})  # no model


class ReadRunTest(unittest.TestCase):
    """A time history with one parachute, written out by hand in the columns read_run wants."""

    HEADER = ",".join(plot_run.PAYLOAD_COLUMNS + ["d.status"]
                      + [f"d.{c}" for c in plot_run.PARACHUTE_COLUMNS])

    def row(self, t):
        numbers = [t] + [float(i) for i in range(1, len(plot_run.PAYLOAD_COLUMNS))]
        return ",".join([repr(x) for x in numbers] + ["open", "1", "2.5", "3", "4"])

    def read(self, text):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "state.csv")
            with open(path, "w") as f:
                f.write(text)
            return plot_run.read_run(path)

    def test_a_torn_last_line_is_dropped(self):
        whole = self.HEADER + "\n" + self.row(0.0) + "\n" + self.row(0.01) + "\n"
        columns, statuses, parachutes = self.read(whole + self.row(0.02)[:17])
        self.assertEqual(parachutes, ["d"])
        self.assertEqual(list(columns["time_s"]), [0.0, 0.01])
        self.assertEqual(list(statuses["d"]), ["open", "open"])

    def test_whole_rows_are_all_read(self):
        whole = self.HEADER + "\n" + self.row(0.0) + "\n" + self.row(0.01) + "\n"
        columns, _, _ = self.read(whole)
        self.assertEqual(list(columns["time_s"]), [0.0, 0.01])


if __name__ == "__main__":
    unittest.main()
