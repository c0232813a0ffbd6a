"""YADE adapter (packings, contact verification): not implemented yet, see issue 6."""
