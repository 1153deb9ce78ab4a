"""End-to-end tests of the `foliate` command: exit codes, summary lines,
validation of hand-corrupted plans, and every bad-input case giving one line
`error: FILE[:LINE]: FIELD: REASON` with exit code 2.

Run by ctest as: python3 cli_test.py FOLIATE_BINARY SOURCE_DIR WORK_DIR
"""
import json
import os
import re
import subprocess
import sys
import unittest

FOLIATE, SOURCE, WORK = (os.path.abspath(p) for p in sys.argv[1:4])
del sys.argv[1:4]
SCENE = os.path.join(SOURCE, "scenes", "regrasp.yaml")
ROBOTS = os.path.join(SOURCE, "robots")
ERROR_LINE = re.compile(r"^error: [^:\s][^:]*(:\d+)?: [^:]+: .+$")


def run(*args):
    return subprocess.run([FOLIATE, *args], capture_output=True, text=True, timeout=300)


def write(name, text):
    path = os.path.join(WORK, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def scene_variant(name, old, new):
    """regrasp.yaml with one substitution, robot paths made absolute."""
    with open(SCENE) as f:
        text = f.read()
    text = text.replace("../robots/", ROBOTS + "/")
    assert old in text, old
    return write(name, text.replace(old, new, 1))


class CliTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.makedirs(WORK, exist_ok=True)
        cls.plan_path = os.path.join(WORK, "reach.json")
        r = run("plan", SCENE, "--task", "reach", "--planner", "motion", "--seed", "1", "-o", cls.plan_path)
        assert r.returncode == 0, r.stdout + r.stderr
        cls.plan_stdout = r.stdout
        with open(cls.plan_path) as f:
            cls.plan = json.load(f)

    def assertBadInput(self, result, *fragments):
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        lines = result.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertRegex(lines[0], ERROR_LINE)
        for fragment in fragments:
            self.assertIn(fragment, lines[0])

    # --- the happy path -------------------------------------------------
    def test_check_lists_the_seven_benchmark_tasks(self):
        r = run("check", SCENE)
        self.assertEqual(r.returncode, 0, r.stderr)
        tasks = re.findall(r"^  (ch3-\d)\b", r.stdout, re.M)
        self.assertEqual(tasks, [f"ch3-{i}" for i in range(1, 8)])
        self.assertIn("reach", r.stdout)
        self.assertIn("iiwa_joint_7", r.stdout)

    def test_plan_prints_one_summary_line_and_validates(self):
        self.assertEqual(len(self.plan_stdout.strip().splitlines()), 1)
        self.assertRegex(self.plan_stdout, r"solved reach.*cost [0-9.]+.*planning time [0-9.]+ s, 0 transitions, valid")
        r = run("validate", SCENE, self.plan_path)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertTrue(r.stdout.startswith("valid"))

    def test_no_plan_in_time_exits_1(self):
        r = run("plan", SCENE, "--task", "reach", "--time", "0")
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)

    def test_every_subcommand_has_help(self):
        for sub in ["check", "plan", "validate", "view", "run"]:
            r = run(sub, "--help")
            self.assertEqual(r.returncode, 0, sub)
            self.assertIn("Usage", r.stdout + r.stderr)

    # --- hand-corrupted plans ------------------------------------------
    def corrupted(self, name, edit):
        plan = json.loads(json.dumps(self.plan))
        edit(plan)
        return write(name, json.dumps(plan))

    def test_validate_rejects_limit_violation(self):
        def edit(p):
            p["segments"][0]["samples"][1]["q"][3] = 2.5  # joint 4 limit is 120 deg
        r = run("validate", SCENE, self.corrupted("limit.json", edit))
        self.assertEqual(r.returncode, 1)
        self.assertIn("invalid: limit", r.stdout)
        self.assertIn("iiwa_joint_4", r.stdout)

    def test_validate_rejects_collision(self):
        def edit(p):
            s = p["segments"][0]["samples"]
            # Fold the arm down through the floor and tables.
            bad = dict(s[0]); bad["q"] = [0.0, 1.9, 0.0, 0.5, 0.0, 0.0, 0.0]; bad["t"] = s[0]["t"]
            s.insert(1, bad)
        r = run("validate", SCENE, self.corrupted("collision.json", edit))
        self.assertEqual(r.returncode, 1, r.stdout)
        self.assertIn("invalid: collision", r.stdout)
        self.assertIn("collides with", r.stdout)

    def test_validate_rejects_illegal_transition(self):
        def edit(p):
            seg = p["segments"][0]
            second = json.loads(json.dumps(seg))
            seg["samples"] = seg["samples"][:2]
            second["samples"] = second["samples"][1:]
            second["attachments"][0] = {"kind": "grasped", "parent": 0, "feature": 0,
                                        "relative": {"xyz": [0, 0, 0], "quat_wxyz": [1, 0, 0, 0]}}
            p["segments"].append(second)
        r = run("validate", SCENE, self.corrupted("transition.json", edit))
        self.assertEqual(r.returncode, 1, r.stdout)
        self.assertIn("invalid: transition", r.stdout)
        self.assertIn("cube", r.stdout)

    # --- bad input --------------------------------------------------------
    def test_missing_scene_file(self):
        self.assertBadInput(run("check", os.path.join(WORK, "nope.yaml")), "nope.yaml")

    def test_malformed_yaml(self):
        path = write("malformed.yaml", "name: x\nrobots: [\n  - {name: a\n")
        self.assertBadInput(run("check", path), "malformed.yaml")

    def test_malformed_urdf(self):
        urdf = write("broken.urdf", "<robot name='r'><link name='a'></robot>")
        path = scene_variant("bad_urdf.yaml", ROBOTS + "/iiwa14_gripper.urdf", urdf)
        self.assertBadInput(run("check", path), "broken.urdf")

    def test_missing_urdf(self):
        path = scene_variant("missing_urdf.yaml", ROBOTS + "/iiwa14_gripper.urdf", os.path.join(WORK, "absent.urdf"))
        self.assertBadInput(run("check", path), "absent.urdf")

    def test_unknown_joint(self):
        path = scene_variant("unknown_joint.yaml", "in_box: {iiwa_joint_1:", "in_box: {iiwa_joint_9:")
        self.assertBadInput(run("check", path), "iiwa_joint_9")

    def test_unknown_link(self):
        path = scene_variant("unknown_link.yaml", "link: grasp_frame", "link: no_such_link")
        self.assertBadInput(run("check", path), "no_such_link")

    def test_unknown_task(self):
        self.assertBadInput(run("plan", SCENE, "--task", "ch3-99"), "ch3-99")

    def test_unknown_planner(self):
        self.assertBadInput(run("plan", SCENE, "--task", "reach", "--planner", "teleport"), "teleport")

    def test_bad_planner_parameter(self):
        self.assertBadInput(run("plan", SCENE, "--task", "reach", "--param", "shortcut=perhaps"), "shortcut")

    def test_non_unit_quaternion(self):
        path = scene_variant("quat.yaml", "base: {xyz: [0, 0, 0]}", "base: {xyz: [0, 0, 0], quat_wxyz: [1, 1, 0, 0]}")
        self.assertBadInput(run("check", path), "quat")

    def test_negative_limit(self):
        limits = os.path.join(ROBOTS, "iiwa14.limits.yaml")
        with open(limits) as f:
            text = f.read()
        bad = write("negative.limits.yaml", re.sub(r"(iiwa_joint_3:\s*)([0-9.]+)", r"\1-\2", text, count=1))
        path = scene_variant("negative_limit.yaml", ROBOTS + "/iiwa14.limits.yaml", bad)
        self.assertBadInput(run("check", path), "iiwa_joint_3")

    # --- manipulation planners: what the domain needs ---------------------
    def test_manipulation_task_object_without_grasps(self):
        path = scene_variant("no_grasps.yaml", "grasps: cube_faces", "grasps: []")
        self.assertBadInput(run("plan", path, "--task", "ch3-1", "--planner", "rmr-star", "--param", "n=1"), "grasps")

    def test_manipulation_goal_that_no_placement_can_reach(self):
        path = scene_variant("goal_unsampled.yaml", "max: [0.08, 0.18]}", "max: [0.08, 0.18], sample: false}")
        for planner in ("rmr-star", "ptr"):
            self.assertBadInput(run("plan", path, "--task", "ch3-1", "--planner", planner, "--param",
                                    "n=1" if planner == "rmr-star" else "shortcut=true"), "no placement can reach")

    def test_manipulation_without_placement_regions(self):
        with open(SCENE) as f:
            text = f.read().replace("../robots/", ROBOTS + "/")
        for region in ("max: [0.08, 0.18]}", "max: [0.004, 0.004]}", "max: [0.02, 0.02]}"):
            assert region in text, region
            text = text.replace(region, region[:-1] + ", sample: false}", 1)
        path = write("no_regions.yaml", text)
        self.assertBadInput(run("plan", path, "--task", "ch3-1", "--planner", "rmr-star", "--param", "n=1"),
                            "no placement region")

    def test_manipulation_planner_on_a_motion_task(self):
        self.assertBadInput(run("plan", SCENE, "--task", "reach", "--planner", "rmr-star"), "object goal")

    def test_start_state_in_collision(self):
        # The arm folded down into the lower table as the start of `reach`.
        path = scene_variant("start_collision.yaml", "configurations:\n",
                             "configurations:\n  folded: {iiwa_joint_2: 1.9, iiwa_joint_4: 0.5}\n")
        with open(path) as f:
            text = f.read()
        start = re.search(r"  reach:\n(.*?\n)    start:\n      configuration: (\w+)", text, re.S)
        self.assertIsNotNone(start)
        text = text[:start.start(2)] + "folded" + text[start.end(2):]
        path = write("start_collision.yaml", text)
        self.assertBadInput(run("check", path), "start", "collision")
        self.assertBadInput(run("plan", path, "--task", "reach"), "collision")

    def test_malformed_plan_file(self):
        path = write("bad_plan.json", '{"format": "foliate-plan", "version": 1,')
        self.assertBadInput(run("validate", SCENE, path), "bad_plan.json")


CH4 = os.path.join(SOURCE, "scenes", "ch4-1.yaml")
SEQUENCE = os.path.join(SOURCE, "bench", "suites", "data", "ch4-1-pick-place.json")
SPHERE = os.path.join(SOURCE, "bench", "suites", "data", "ch4-sphere-disturbances.yaml")
VIEWER_TEMPLATE = os.path.join(SOURCE, "viewer", "dist", "viewer.html")


def foliate_run(*extra, log="run_log.json"):
    path = os.path.join(WORK, log)
    return run("run", CH4, "--task", "ch4-1", "--controllers", SEQUENCE, *extra, "-o", path), path


class RunTest(unittest.TestCase):
    """`foliate run`: execute a controller sequence (docs/execution.md)."""

    assertBadInput = CliTest.assertBadInput

    @classmethod
    def setUpClass(cls):
        os.makedirs(WORK, exist_ok=True)

    def test_run_executes_the_sequence_and_its_log_validates(self):
        r, path = foliate_run(log="run_plain.json")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertEqual(len(r.stdout.strip().splitlines()), 1, r.stdout)
        self.assertRegex(r.stdout, r"^run ch4-1: completed after [0-9.]+ s \(6 of 6 controllers reached.*"
                                   r"0 collisions, 0 limit violations")
        with open(path) as f:
            log = json.load(f)
        self.assertTrue(log["timed"])
        self.assertEqual(log["planner"], "execute")
        self.assertTrue(log["stats"]["success"])
        self.assertNotIn("obstacle_tracks", log)
        self.assertEqual([s["label"] for s in log["segments"]],
                         ["transit", "grasp", "transfer", "place", "transit", "transit"])
        v = run("validate", CH4, path)
        self.assertEqual(v.returncode, 0, v.stdout + v.stderr)

    def test_run_with_the_sphere_logs_its_track_for_the_viewer(self):
        r, path = foliate_run("--disturb", SPHERE, "--log-every", "1", log="run_sphere.json")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertRegex(r.stdout, r"sphere 0\.0[2-9][0-9]* m; 0 collisions")
        with open(path) as f:
            log = json.load(f)
        track = log["obstacle_tracks"][0]
        self.assertEqual(track["name"], "arm")
        self.assertEqual(track["shapes"][0], {"type": "sphere", "radius": 0.08,
                                              "origin": {"xyz": [0, 0, 0], "quat_wxyz": [1, 0, 0, 0]}})
        samples = sum(len(s["samples"]) for s in log["segments"])
        self.assertGreater(samples, 5000)  # every cycle at 200 Hz
        self.assertGreaterEqual(log["stats"]["min_sphere_distance_m"], 0.02 - 1e-6)
        if os.path.exists(VIEWER_TEMPLATE):
            page = os.path.join(WORK, "run_sphere.html")
            v = run("view", path, "--template", VIEWER_TEMPLATE, "-o", page)
            self.assertEqual(v.returncode, 0, v.stdout + v.stderr)
            with open(page) as f:
                self.assertIn('"extra":true', f.read())

    def test_failed_run_exits_1_and_still_writes_the_log(self):
        r, path = foliate_run("--time", "3", log="run_short.json")
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("run ch4-1: time_limit after 3.005 s", r.stdout)
        with open(path) as f:
            log = json.load(f)
        self.assertEqual(log["stats"]["outcome"], "time_limit")
        self.assertEqual(log["stats"]["controllers"][1]["status"], "interrupted")

    def test_bad_disturbance_files(self):
        cases = [
            ("drops:\n  - {object: ball, t: 1}\n", "drops[0].object", "unknown object 'ball'"),
            ("spheres:\n  - {radius: -0.1, path: [{t: 0, xyz: [0, 0, 1]}]}\n", "spheres[0].radius", "positive"),
            ("spheres:\n  - radius: 0.1\n    path:\n      - {t: 2, xyz: [0, 0, 1]}\n      - {t: 1, xyz: [0, 0, 2]}\n",
             "spheres[0].path[1].t", "must increase"),
            ("spheres:\n  - {radius: 0.1, path: []}\n", "spheres[0].path", "waypoints"),
            ("spheres:\n  - {radius: 0.1, path: [{t: 0, xyz: [0, 1]}]}\n", "spheres[0].path[0].xyz", "[x, y, z]"),
            ("spheres:\n  - {name: left_table, radius: 0.1, path: [{t: 0, xyz: [0, 0, 1]}]}\n", "spheres[0].name",
             "already names"),
            ("measured_poses:\n  - {object: cube, t: -1, offset: {yaw: 1}}\n", "measured_poses[0].t", ">= 0"),
            ("gusts: []\n", "gusts", "unknown key"),
        ]
        for i, (text, field, reason) in enumerate(cases):
            with self.subTest(field=field):
                path = write(f"disturb_{i}.yaml", text)
                r, _ = foliate_run("--disturb", path, log=f"bad_disturb_{i}.json")
                self.assertBadInput(r, f"disturb_{i}.yaml", field, reason)
        r, _ = foliate_run("--disturb", os.path.join(WORK, "no_such.yaml"), log="bad_missing.json")
        self.assertBadInput(r, "no_such.yaml")

    def test_bad_controller_sequences(self):
        with open(SEQUENCE) as f:
            good = json.load(f)
        bad_mode = json.loads(json.dumps(good))
        bad_mode["controllers"][3]["target_mode"] = "cube@nowhere/top"
        r = run("run", CH4, "--task", "ch4-1", "--controllers", write("seq_bad_mode.json", json.dumps(bad_mode)),
                "-o", os.path.join(WORK, "x.json"))
        self.assertBadInput(r, "seq_bad_mode.json", "controllers[3].target_mode", "cube@nowhere/top")
        short = json.loads(json.dumps(good))
        short["controllers"][0]["target"] = [0.0, 1.0]
        r = run("run", CH4, "--task", "ch4-1", "--controllers", write("seq_short.json", json.dumps(short)),
                "-o", os.path.join(WORK, "x.json"))
        self.assertBadInput(r, "seq_short.json", "controllers[0].target")
        # The start state (the cube on the right table) is not in the first controller's mode.
        r = run("run", CH4, "--task", "ch4-1", "--controllers",
                write("seq_wrong_start.json", json.dumps({"controllers": good["controllers"][2:]})),
                "-o", os.path.join(WORK, "x.json"))
        self.assertBadInput(r, "start", "cube@right_table/bottom")
        for name, text in [("seq_empty.json", "[]"), ("seq_malformed.json", "[{\"kind\": \n")]:
            with self.subTest(name=name):
                r = run("run", CH4, "--task", "ch4-1", "--controllers", write(name, text),
                        "-o", os.path.join(WORK, "x.json"))
                self.assertBadInput(r, name)
        r = run("run", CH4, "--task", "ch4-9", "--controllers", SEQUENCE, "-o", os.path.join(WORK, "x.json"))
        self.assertBadInput(r, "ch4-9")

    def test_bad_options_exit_2(self):
        for option, value in [("--rate", "0"), ("--time", "-1"), ("--log-every", "0")]:
            with self.subTest(option=option):
                r, _ = foliate_run(option, value, log="bad_option.json")
                self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        r = run("run", "--help")
        self.assertEqual(r.returncode, 0)
        self.assertIn("--controllers", r.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
