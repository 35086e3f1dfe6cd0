# an element length that would make billions of elements
extend: small.yaml
mesh: {element_length_mm: 0.000001}
