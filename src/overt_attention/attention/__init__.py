"""What the modes attend with: the attention memory in world directions, proto-objects, the attended object's inhibition and habituation, the social saliency of people."""
