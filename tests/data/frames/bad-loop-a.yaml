# extends bad-loop-b.yaml, which extends this file
extend: bad-loop-b.yaml
