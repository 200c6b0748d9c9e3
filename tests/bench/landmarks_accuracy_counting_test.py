#!/usr/bin/env python3
"""The counting of bench/landmarks_accuracy.py (issue 28, ruling 1): a view counts for recall when
truth.csv marks the landmark visible and its truth box is at least 8 px wide and 8 px high at
1440 px panorama width, in proportion for other widths. Checked on a small synthetic truth file."""
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import landmarks_accuracy as la  # noqa: E402

HEADER = "frame,kind,id,x,y,w,h,visible\n"  # as the simulator writes it


def write_recording(rows):
    """A folder with only truth.csv, which is what read_truth reads."""
    d = tempfile.mkdtemp()
    path = os.path.join(d, "truth.csv")
    with open(path, "w") as f:
        f.write(HEADER)
        for r in rows:
            f.write(",".join(str(v) for v in r) + "\n")
    return d


class CountedViews(unittest.TestCase):
    def test_floor_scales_with_the_panorama_width(self):
        self.assertTrue(la.counted_view((0, 0, 8, 8), 1440))
        self.assertFalse(la.counted_view((0, 0, 7.9, 30), 1440))
        self.assertFalse(la.counted_view((0, 0, 30, 7.9), 1440))
        self.assertTrue(la.counted_view((0, 0, 4, 4), 720))    # 8 px at 1440 is 4 px at 720
        self.assertFalse(la.counted_view((0, 0, 3.9, 4), 720))
        self.assertFalse(la.counted_view((0, 0, 15, 15), 2880))  # 16 px at 2880

    def test_recall_over_counted_views_and_the_rest_apart(self):
        # Landmark 0 in 6 frames at 720 px width (floor 4 px): frames 0-3 counted (one of them
        # missed), frames 4-5 are slivers (one found); frame 6 is not visible. One false
        # detection in frame 6.
        recording = write_recording([
            (0, "landmark", 0, 100, 50, 20, 20, 1),
            (1, "landmark", 0, 110, 50, 20, 20, 1),
            (2, "landmark", 0, 120, 50, 4, 4, 1),
            (3, "landmark", 0, 130, 50, 10, 6, 1),
            (4, "landmark", 0, 140, 50, 3, 20, 1),
            (5, "landmark", 0, 150, 50, 20, 3, 1),
            (6, "landmark", 0, 0, 0, 0, 0, 0),
        ])
        truth = la.read_truth(recording)
        dets = {(0, 0): ((100, 50, 20, 20), 1.0), (0, 1): ((110, 50, 20, 20), 1.0), (0, 3): ((130, 50, 10, 6), 1.0),
                (0, 5): ((150, 50, 20, 3), 1.0), (0, 6): ((300, 50, 20, 20), 1.0)}
        f = la.detection_figures(dets, truth, 0, 720)
        self.assertEqual(f["visible_frames"], 6)
        self.assertEqual(f["counted_frames"], 4)
        self.assertAlmostEqual(f["recall"], 3 / 4)
        self.assertEqual(f["uncounted_frames"], 2)
        self.assertAlmostEqual(f["recall_uncounted"], 1 / 2)
        self.assertAlmostEqual(f["recall_visible"], 4 / 6)
        self.assertEqual(f["detections"], 5)
        self.assertAlmostEqual(f["precision"], 4 / 5)  # precision counts every detection
        self.assertAlmostEqual(f["counted_min_px"], 4.0)


if __name__ == "__main__":
    unittest.main()
