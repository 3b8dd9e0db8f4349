"""Readers and writers: catalogs, detections, atsg.json and its JSON Schema; atomic output."""
