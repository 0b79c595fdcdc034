# SPDX-License-Identifier: Apache-2.0
"""LICENSE and CITATION.cff: the license the sources name, and a citation
whose version is the project's and which cites the paper shoal implements."""

from __future__ import annotations

import sys
import unittest
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "deploy"))
from shoal_deploy import version  # noqa: E402


class Citation(unittest.TestCase):
    def test_license_is_apache_2(self) -> None:
        text = (ROOT / "LICENSE").read_text()
        self.assertIn("Apache License", text)
        self.assertIn("Version 2.0, January 2004", text)

    def test_citation_file(self) -> None:
        cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
        self.assertEqual(cff["cff-version"], "1.2.0")
        for key in ("message", "title", "authors", "version", "license"):
            self.assertIn(key, cff)
        self.assertEqual(str(cff["version"]), version.version(ROOT))
        self.assertEqual(cff["license"], "Apache-2.0")
        paper = cff["preferred-citation"]
        self.assertEqual(paper["type"], "article")
        self.assertEqual(paper["doi"], "10.3390/app10051732")
        self.assertEqual([a["family-names"] for a in paper["authors"]],
                         ["Pham", "Soriano", "Ngo", "Gies"])
        self.assertEqual(paper["year"], 2020)


if __name__ == "__main__":
    unittest.main()
