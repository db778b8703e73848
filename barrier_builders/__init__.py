"""Barrier nets as pure data (nodes, bonds, anchors) in the channel frame; no YADE here."""
