// placeholder: owned by a helper, replaced soon
