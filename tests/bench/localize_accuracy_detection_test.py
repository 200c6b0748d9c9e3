#!/usr/bin/env python3
"""Table 1's detection rate over the frames in which the landmark is visible (issue 28, ruling 2):
bench/localize_accuracy.py's visible_detection on a small synthetic truth file and estimates."""
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import localize_accuracy as la  # noqa: E402


class VisibleDetection(unittest.TestCase):
    def test_share_of_the_visible_frames_with_an_estimate(self):
        d = tempfile.mkdtemp()
        with open(os.path.join(d, "truth.csv"), "w") as f:
            f.write("frame,kind,id,x,y,w,h,visible\n")
            for frame in range(5):  # landmark 0 visible in frames 0-3, landmark 1 in frame 4 only
                f.write("%d,landmark,0,10,10,20,20,%d\n" % (frame, int(frame < 4)))
                f.write("%d,landmark,1,50,10,20,20,%d\n" % (frame, int(frame == 4)))
                f.write("%d,anchor,0,90,10,20,20,1\n" % frame)
        est = os.path.join(d, "estimates.csv")
        with open(est, "w") as f:
            f.write("frame,estimator,x,y,weight,support,low_confidence\n")
            for frame, name in ((0, "landmark/0"), (2, "landmark/0"), (4, "landmark/0"), (0, "fused"),
                                (1, "landmark/1")):
                f.write("%d,%s,1,1,1,1,0\n" % (frame, name))
        v = la.visible_detection(d, est)
        self.assertEqual(v["0"], {"visible_frames": 4, "detected": 2, "rate": 0.5})  # frame 4: not visible
        self.assertEqual(v["1"], {"visible_frames": 1, "detected": 0, "rate": 0.0})  # frame 1: not visible


if __name__ == "__main__":
    unittest.main()
